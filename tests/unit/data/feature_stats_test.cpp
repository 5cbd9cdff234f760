#include "data/feature_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace phasefusion::data {
namespace {

TEST(FeatureStats, MeanAndGroupAveragedPopulationStd) {
    motion::HmlLayout layout(22);
    motion::FeatureFrames a(2, layout.dim), b(1, layout.dim);
    // ric column 0 takes 0, 2, 4 (std sqrt(8/3)); ric column 1 is constant; others are 0.
    a.row(0)[layout.ric.begin] = 0, a.row(1)[layout.ric.begin] = 2, b.row(0)[layout.ric.begin] = 4;
    for (auto* f : {&a, &b})
        for (int t = 0; t < f->n_frames; ++t) f->row(t)[layout.ric.begin + 1] = 5;
    auto s = compute_feature_stats({&a, &b}, layout);
    EXPECT_FLOAT_EQ(s.mean[layout.ric.begin], 2.f);
    EXPECT_FLOAT_EQ(s.mean[layout.ric.begin + 1], 5.f);
    float group = static_cast<float>(std::sqrt(8.0 / 3.0) / layout.ric.size);
    for (int k = layout.ric.begin; k < layout.ric.end(); ++k) EXPECT_FLOAT_EQ(s.std[k], group) << k;
    // Every other group never varies: its std is set to 1.
    EXPECT_FLOAT_EQ(s.std[layout.root_y.begin], 1.f);
    EXPECT_EQ(s.n_zero_groups, 6);
}

}  // namespace
}  // namespace phasefusion::data
