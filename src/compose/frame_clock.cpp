#include "compose/frame_clock.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::compose {

void validate_clock(const FrameClock& c) {
    PF_EXPECT_INPUT(std::isfinite(c.fps) && c.fps >= 1 && c.fps <= 240, (Where{"", 0, "--fps"}),
                    "must be in [1, 240] frames per second, got {}", c.fps);
    PF_EXPECT_INPUT(std::isfinite(c.tempo) && c.tempo >= 0.5 && c.tempo <= 2, (Where{"", 0, "--tempo"}),
                    "must be in [0.5, 2] (0.5: half speed), got {}", c.tempo);
}

LatticePlan plan_lattice(int n_out, double step, int t0, int context, int max_density) {
    PF_CHECK(n_out >= 1 && step > 0 && context >= 0 && max_density >= 1, "bad lattice request");
    LatticePlan p;
    p.density = max_density;
    for (int g = 1; g <= max_density; ++g) {
        const double q = step * g;
        if (std::abs(q - std::round(q)) < 1e-9) {
            p.density = g;
            break;
        }
    }
    const int G = p.density;
    // Lattice index q = (t - t0) * G counts from t0; point q is sub-grid q mod G, model frame q div G.
    std::vector<long long> q0(n_out);
    std::vector<float> w(n_out);
    long long q_max = 0;
    for (int j = 0; j < n_out; ++j) {
        const double q = j * step * G;
        double base    = std::floor(q + 1e-6);
        double frac    = q - base;
        if (frac < 1e-6) frac = 0;
        q0[j] = static_cast<long long>(base);
        w[j]  = static_cast<float>(frac);
        q_max = std::max(q_max, q0[j] + (frac > 0 ? 1 : 0));
    }
    p.m_first = t0 - context;
    p.n_m     = static_cast<int>(q_max / G) + 1 + 2 * context;
    p.reads.resize(n_out);
    for (int j = 0; j < n_out; ++j) {
        const long long a = q0[j], b = q0[j] + 1;
        auto& r = p.reads[j];
        r.g0    = static_cast<int>(a % G);
        r.m0    = static_cast<int>(a / G) + context;
        r.g1    = static_cast<int>(b % G);
        r.m1    = std::min(static_cast<int>(b / G) + context, p.n_m - 1);
        r.w1    = w[j];
    }
    return p;
}

}  // namespace phasefusion::compose
