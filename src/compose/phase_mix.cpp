#include "compose/phase_mix.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::compose {

std::vector<float> mix_phase_params(const std::vector<float>& a, const std::vector<float>& b, double w) {
    PF_CHECK(a.size() == b.size() && a.size() % 3 == 0, "mix needs two X of the same [3, M] shape");
    PF_EXPECT_INPUT(std::isfinite(w) && w >= 0 && w <= 1, (Where{"", 0, "--mix-weight"}),
                    "must be in [0, 1], got {}", w);
    const size_t M = a.size() / 3;
    std::vector<float> out(a.size());
    constexpr double kTwoPi = 6.283185307179586;
    for (size_t i = 0; i < M; ++i) {
        const double re =
            (1 - w) * a[i] * std::cos(kTwoPi * a[M + i]) + w * b[i] * std::cos(kTwoPi * b[M + i]);
        const double im =
            (1 - w) * a[i] * std::sin(kTwoPi * a[M + i]) + w * b[i] * std::sin(kTwoPi * b[M + i]);
        out[i]         = static_cast<float>(std::hypot(re, im));
        out[M + i]     = static_cast<float>(std::atan2(im, re) / kTwoPi);
        out[2 * M + i] = static_cast<float>((1 - w) * a[2 * M + i] + w * b[2 * M + i]);
    }
    return out;
}

std::vector<double> segment_weights(double t, const std::vector<double>& joins,
                                    const std::vector<double>& windows) {
    PF_CHECK(joins.size() == windows.size(), "one window per join");
    const size_t n = joins.size() + 1;
    // s[i]: how far join i has handed over to segment i + 1 at t.
    std::vector<double> s(joins.size());
    for (size_t i = 0; i < joins.size(); ++i) {
        const double W = windows[i];
        if (W <= 0) {
            s[i] = t >= joins[i] ? 1.0 : 0.0;
        } else {
            const double u = std::clamp((t - (joins[i] - W / 2)) / W, 0.0, 1.0);
            s[i]           = u * u * (3 - 2 * u);
        }
    }
    std::vector<double> w(n, 1.0);
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) w[i] *= s[i - 1];
        if (i + 1 < n) w[i] *= 1 - s[i];
    }
    return w;
}

}  // namespace phasefusion::compose
