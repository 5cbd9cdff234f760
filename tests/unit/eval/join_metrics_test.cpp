// Join sets on tracks with known steps and jerk: a root walking at constant speed has zero jerk,
// so a single jump of size h at the join gives the jerk h * (1, -2, 1) on the three jerk frames
// that see it (a step's third difference).
#include "eval/join_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace phasefusion::eval {
namespace {

// One joint walking x = 0.01 t m, plus `jump` m from frame `join` on.
motion::JointPositions walk(int n_frames, int join, double jump) {
    motion::JointPositions p(n_frames, 1);
    for (int t = 0; t < n_frames; ++t) p.set(t, 0, {0.01 * t + (t >= join ? jump : 0.0), 0, 0});
    return p;
}

TEST(JoinMetrics, StepAndJerkOfAKnownJump) {
    JoinSet set(10);
    set.add(walk(40, 20, 0.1), 20);
    ASSERT_EQ(set.size(), 1);
    EXPECT_NEAR(set.step_mm[0], 110.0, 1e-9);    // 0.01 walk + 0.1 jump
    EXPECT_NEAR(set.step_ratio[0], 11.0, 1e-9);  // median frame step 0.01
    ASSERT_EQ(set.jerk_curves[0].size(), 7u);    // W - 3
    const auto s = summarize_joins(set, 0.0);
    EXPECT_NEAR(s["peak_jerk"].get<double>(), 0.2, 1e-9);        // |2 h|
    EXPECT_NEAR(s["area_under_jerk"].get<double>(), 0.4, 1e-9);  // (1 + 2 + 1) h
    EXPECT_NEAR(s["join_step_mm"].get<double>(), 110.0, 1e-9);
    EXPECT_EQ(s["joins"].get<int>(), 1);
}

TEST(JoinMetrics, AreaUnderJerkIsAgainstTheRealLevel) {
    JoinSet set(10);
    set.add(walk(40, 20, 0.0), 20);  // no jump: zero jerk everywhere
    const auto s = summarize_joins(set, 0.5);
    EXPECT_NEAR(s["area_under_jerk"].get<double>(), 7 * 0.5, 1e-9);
    EXPECT_NEAR(s["peak_jerk"].get<double>(), 0.0, 1e-9);
}

TEST(JoinMetrics, RealJoinsTakeTheMiddleOfLongEnoughTakes) {
    // 30 frames (>= 10 + 4) with a jump at its middle (15); 8 frames is too short and is skipped.
    const auto r = real_joins({walk(30, 15, 0.2), walk(8, 4, 5.0)}, 10);
    ASSERT_EQ(r.joins.size(), 1);
    EXPECT_NEAR(r.joins.step_mm[0], 210.0, 1e-9);
    // The level: mean max-joint jerk over the 27 jerk frames of the long take: 4 h / 27.
    EXPECT_NEAR(r.jerk_level, 4 * 0.2 / 27, 1e-9);
}

TEST(JoinMetrics, EmptySetIsAnError) {
    EXPECT_THROW(summarize_joins(JoinSet(10), 0.0), Error);
}

}  // namespace
}  // namespace phasefusion::eval
