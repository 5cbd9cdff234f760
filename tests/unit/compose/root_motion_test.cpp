// Root increments at other rates, and a loop's root: heading back after each cycle, in place pinned.
#include "compose/root_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"

namespace phasefusion::compose {
namespace {

motion::FeatureFrames random_features(int T, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.f, 0.05f);
    motion::FeatureFrames f(T, motion::HmlLayout(22).dim);
    for (float& v : f.values) v = n(rng);
    return f;
}

TEST(RootMotion, IncrementsScaleWithTheStepAndNothingElseDoes) {
    const motion::HmlLayout L(22);
    auto f       = random_features(10, 1);
    const auto g = f;
    scale_frame_increments(f, 1.0 / 3);
    for (int t = 0; t < 10; ++t)
        for (int c = 0; c < L.dim; ++c) {
            const bool inc = (c >= L.root_rot_velocity.begin && c < L.root_rot_velocity.end()) ||
                             (c >= L.root_linear_velocity.begin && c < L.root_linear_velocity.end()) ||
                             (c >= L.local_velocity.begin && c < L.local_velocity.end());
            EXPECT_FLOAT_EQ(f.row(t)[c], inc ? g.row(t)[c] / 3.f : g.row(t)[c]) << L.describe_column(c);
        }
    auto h = g;
    scale_frame_increments(h, 1.0);
    EXPECT_EQ(h.values, g.values);
}

// After fix_loop_root the recovered heading after n frames is the heading at frame 0, so a cycle's
// drift is the same vector every cycle; in place, the root never leaves the origin.
TEST(RootMotion, LoopRootReturnsTheHeadingAndInPlaceStaysPut) {
    const motion::HmlLayout L(22);
    auto f = random_features(41, 2);
    for (int t = 0; t < 41; ++t) f.row(t)[L.root_rot_velocity.begin] += 0.03f;  // a turning cycle
    auto travel = f;
    fix_loop_root(travel, 40, false);
    double yaw = 0;
    for (int t = 0; t < 40; ++t) yaw += travel.row(t)[L.root_rot_velocity.begin];
    EXPECT_NEAR(yaw, 0, 1e-5);
    for (int t = 0; t < 41; ++t)
        EXPECT_FLOAT_EQ(travel.row(t)[L.root_linear_velocity.begin], f.row(t)[L.root_linear_velocity.begin]);
    auto still = f;
    fix_loop_root(still, 40, true);
    const auto j = motion::recover_from_ric(still, 22);
    for (int t = 0; t < 41; ++t) {
        EXPECT_EQ(j.at(t, 0).x, 0.0);
        EXPECT_EQ(j.at(t, 0).z, 0.0);
    }
    EXPECT_THROW(fix_loop_root(still, 42, false), Error);
}

// A clip and its copy turned 30 degrees about Y and moved: continuing from the copy's frame 0 puts
// the clip exactly onto the copy, every frame.
TEST(RootMotion, ContinueFromStandsWhereTheSourceFrameStands) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    motion::JointPositions g(6, 22);
    for (double& v : g.xyz) v = u(rng);
    const double th = 30 * M_PI / 180, c = std::cos(th), s = std::sin(th);
    motion::JointPositions src = g;
    for (int t = 0; t < 6; ++t)
        for (int j = 0; j < 22; ++j) {
            const auto p = g.at(t, j), r = g.at(0, 0);
            const double x = p.x - r.x, z = p.z - r.z;
            src.set(t, j, {2.0 + x * c + z * s, p.y, -1.0 - x * s + z * c});
        }
    auto placed = g;
    continue_from(placed, src, 0);
    for (size_t i = 0; i < placed.xyz.size(); ++i) EXPECT_NEAR(placed.xyz[i], src.xyz[i], 1e-12) << i;
    // From a later frame: frame 0 lands on that frame's root.
    auto later = g;
    continue_from(later, src, 4);
    EXPECT_NEAR(later.at(0, 0).x, src.at(4, 0).x, 1e-12);
    EXPECT_NEAR(later.at(0, 0).z, src.at(4, 0).z, 1e-12);
    EXPECT_EQ(later.at(0, 0).y, g.at(0, 0).y);
    EXPECT_THROW(continue_from(later, src, 6), Error);
}

}  // namespace
}  // namespace phasefusion::compose
