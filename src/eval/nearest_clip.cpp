#include "eval/nearest_clip.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace phasefusion::eval {

std::vector<float> ric_rows(const motion::FeatureFrames& f, const motion::HmlLayout& L) {
    PF_EXPECT_INPUT(f.dim == L.dim, (Where{"", 0, "features"}), "{} columns, the layout has {}", f.dim,
                    L.dim);
    std::vector<float> out;
    out.reserve(static_cast<size_t>(f.n_frames) * L.ric.size);
    for (int t = 0; t < f.n_frames; ++t)
        out.insert(out.end(), f.row(t) + L.ric.begin, f.row(t) + L.ric.end());
    return out;
}

double aligned_distance(const std::vector<float>& g, int Tg, const std::vector<float>& r, int Tr,
                        int n_joints, int window, QueryFrames frames) {
    const size_t width = static_cast<size_t>(n_joints) * 3;
    PF_EXPECT_INPUT(n_joints >= 1 && Tg >= 1 && Tr >= 1 && g.size() == Tg * width && r.size() == Tr * width,
                    (Where{"", 0, "rows"}), "query {} values for {} frames, clip {} for {}, {} joints",
                    g.size(), Tg, r.size(), Tr, n_joints);
    PF_EXPECT_INPUT(window >= 1, (Where{"", 0, "window"}), "must be >= 1, got {}", window);
    const int W  = std::min({window, Tg, Tr});
    const int g0 = frames == QueryFrames::Middle ? (Tg - W) / 2 : 0;
    double best  = std::numeric_limits<double>::infinity();
    for (int s = 0; s + W <= Tr; ++s) {
        double sum = 0;
        // A partial sum already above the best cannot win: stop early.
        for (int t = 0; t < W && sum < best * W * n_joints; ++t) {
            const float* a = &g[(g0 + t) * width];
            const float* b = &r[(s + t) * width];
            for (int j = 0; j < n_joints; ++j)
                sum += std::sqrt((a[3 * j] - b[3 * j]) * (a[3 * j] - b[3 * j]) +
                                 (a[3 * j + 1] - b[3 * j + 1]) * (a[3 * j + 1] - b[3 * j + 1]) +
                                 (a[3 * j + 2] - b[3 * j + 2]) * (a[3 * j + 2] - b[3 * j + 2]));
        }
        best = std::min(best, sum / (static_cast<double>(W) * n_joints));
    }
    return best;
}

}  // namespace phasefusion::eval
