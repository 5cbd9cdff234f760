#include "eval/foot_metrics.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::eval {
namespace {
using motion::JointPositions;

// Every joint at (j * 0.1, 0.5, 0) but the four foot joints, which are placed by the test.
JointPositions figure(int frames) {
    JointPositions p(frames, 22);
    for (int t = 0; t < frames; ++t)
        for (int j = 0; j < 22; ++j) p.set(t, j, {j * 0.1, 0.5, 0});
    return p;
}

TEST(FootMetrics, ContactSpeedCountsOnlyPairsInContactOnBothFrames) {
    JointPositions p = figure(4);
    // The left toe (channel 1) moves 3 cm, then 4 cm (in x and z: 3-4-5), then 0; in contact 0..2.
    p.set(0, 10, {0, 0, 0});
    p.set(1, 10, {0.03, 0, 0});
    p.set(2, 10, {0.03, 0, 0.05});
    p.set(3, 10, {0.03, 0, 0.05});
    // The right ankle (channel 2) moves 1 m a frame but is never in contact.
    for (int t = 0; t < 4; ++t) p.set(t, 8, {static_cast<double>(t), 0.1, 0});
    std::vector<uint8_t> c(16, 0);
    c[0 * 4 + 1] = c[1 * 4 + 1] = c[2 * 4 + 1] = 1;
    // Pairs (0,1): 0.03 m, (1,2): 0.05 m at 20 fps: 0.6 and 1.0 m/s; (2,3) is not both in contact.
    EXPECT_NEAR(contact_foot_speed(p, c, 20), 0.8, 1e-12);
    EXPECT_EQ(contact_foot_speed(p, std::vector<uint8_t>(16, 0), 20), 0.0);
    EXPECT_THROW(contact_foot_speed(p, std::vector<uint8_t>(15, 0), 20), Error);
}

TEST(FootMetrics, BoneSpreadIsTheWorstBone) {
    JointPositions p    = figure(3);
    const auto& parents = motion::t2m_skeleton().parents;
    EXPECT_NEAR(bone_length_spread(p, parents), 0.0, 1e-12);
    // Joint 21 (right wrist, parent 19 at x 1.9) from 0.2 m away to 0.35 m: spread 0.15.
    p.set(1, 21, {1.9 + 0.35, 0.5, 0});
    EXPECT_NEAR(bone_length_spread(p, parents), 0.15, 1e-12);
}

TEST(FootMetrics, BelowFloorAndLowestFoot) {
    JointPositions p       = figure(4);
    const double lowest[4] = {0.02, -0.01, -0.03, 0.0};
    for (int t = 0; t < 4; ++t)
        for (int j : {7, 8, 10, 11}) p.set(t, j, {0, 0.1, 0});
    for (int t = 0; t < 4; ++t) p.set(t, 11, {0, lowest[t], 0});
    EXPECT_NEAR(below_floor(p), (0.01 + 0.03) / 4, 1e-12);
    EXPECT_NEAR(median_lowest_foot(p), 0.0, 1e-12);  // sorted -0.03 -0.01 0 0.02: the upper middle
}

}  // namespace
}  // namespace phasefusion::eval
