#include "data/feature_stats.h"

#include <cmath>

#include "core/error.h"

namespace phasefusion::data {

FeatureStats compute_feature_stats(const std::vector<const motion::FeatureFrames*>& clips,
                                   const motion::HmlLayout& layout) {
    const int D = layout.dim;
    std::vector<double> sum(D, 0.0), mean(D, 0.0), var(D, 0.0);
    double n = 0;
    for (const auto* c : clips) {
        PF_CHECK(c->dim == D, "clip has {} columns, layout {}", c->dim, D);
        for (int t = 0; t < c->n_frames; ++t)
            for (int k = 0; k < D; ++k) sum[k] += c->row(t)[k];
        n += c->n_frames;
    }
    PF_EXPECT_INPUT(n > 0, (Where{"", 0, "train split"}), "no feature frames to compute Mean/Std from");
    for (int k = 0; k < D; ++k) mean[k] = sum[k] / n;
    // Two passes: the one-pass formula loses digits on columns with a large mean (root height).
    for (const auto* c : clips)
        for (int t = 0; t < c->n_frames; ++t)
            for (int k = 0; k < D; ++k) {
                double d = c->row(t)[k] - mean[k];
                var[k] += d * d;
            }
    FeatureStats stats;
    stats.mean.resize(D);
    stats.std.resize(D);
    for (int k = 0; k < D; ++k) stats.mean[k] = static_cast<float>(mean[k]);
    for (const auto& [name, slice] : layout.named_slices()) {
        double group = 0;
        for (int k = slice.begin; k < slice.end(); ++k) group += std::sqrt(var[k] / n);
        group /= slice.size;
        if (group == 0) {
            group = 1;
            ++stats.n_zero_groups;
        }
        for (int k = slice.begin; k < slice.end(); ++k) stats.std[k] = static_cast<float>(group);
    }
    return stats;
}

}  // namespace phasefusion::data
