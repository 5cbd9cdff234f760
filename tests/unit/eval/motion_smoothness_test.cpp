// Smoothness and transition metrics on hand-built tracks whose finite differences, steps and seams
// are known in closed form. Polynomials with integer or dyadic coefficients make the differences
// exact in double; decimal positions (0.1 m) carry a few roundings of about 1e-17 each, so one
// tolerance of 1e-12 covers both and still fails on any wrong frame, joint or weight.
#include "eval/motion_smoothness.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"

namespace phasefusion::eval {
namespace {

using motion::JointPositions;
using motion::Vec3;

constexpr double kTol = 1e-12;

// One track per joint: joint j at frame t is f[j](t).
JointPositions track(int n_frames, const std::vector<std::function<Vec3(int)>>& f) {
    JointPositions p(n_frames, static_cast<int>(f.size()));
    for (int t = 0; t < n_frames; ++t)
        for (int j = 0; j < p.n_joints; ++j) p.set(t, j, f[j](t));
    return p;
}

// A single joint at rest that jumps by `size` metres in x at frame `at` and stays there.
JointPositions step(int n_frames, int at, double size) {
    return track(n_frames, {[=](int t) { return Vec3{t >= at ? size : 0.0, 1.0, 0.0}; }});
}

// The field named by the BadInput error `call` throws, or "no error".
std::string bad_field(const std::function<void()>& call) {
    try {
        call();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        return e.where().field;
    }
    return "no error";
}

TEST(MaxJointJerk, CubicHasConstantThirdDifferenceSummedOverXYZ) {
    // d^3(t^3) = 6 per frame^3, so the L1 over xyz of (t^3, -2 t^3, 0.5 t^3) is 6 * 3.5 = 21.
    const double c = 0.5;
    auto p         = track(10, {[=](int t) {
                       const double t3 = static_cast<double>(t) * t * t;
                       return Vec3{t3, -2 * t3, c * t3};
                   }});
    auto jerk      = max_joint_jerk(p);
    ASSERT_EQ(jerk.size(), 7u);  // T - 3
    for (size_t i = 0; i < jerk.size(); ++i) EXPECT_NEAR(jerk[i], 21.0, kTol) << i;
}

TEST(MaxJointJerk, ConstantVelocityAndAccelerationHaveZeroJerk) {
    auto p = track(12, {
                           [](int t) {
                               return Vec3{3 + 0.25 * t, 1.0, -0.5 * t};
                           },  // constant velocity
                           [](int t) {
                               return Vec3{static_cast<double>(t) * t, 0.0, 2.0};
                           },  // constant acc
                       });
    for (double v : max_joint_jerk(p)) EXPECT_NEAR(v, 0.0, kTol);
}

TEST(MaxJointJerk, TakesTheMaxOverJointsNotTheSum) {
    // Joint 0 jerks 6 per frame in x, joint 1 -12 in z (L1 12), joint 2 none: the max is 12.
    auto p = track(8, {
                          [](int t) {
                              return Vec3{static_cast<double>(t) * t * t, 0, 0};
                          },
                          [](int t) {
                              return Vec3{0, 0, -2.0 * t * t * t};
                          },
                          [](int t) {
                              return Vec3{0.5 * t, 0, 0};
                          },
                      });
    for (double v : max_joint_jerk(p)) EXPECT_NEAR(v, 12.0, kTol);
}

TEST(MaxJointJerk, StepGivesOneTwoOneBeforeTheNewFrame) {
    // The third difference of a unit step at frame 10 is +1, -2, +1 on jerk frames 7, 8, 9 (the
    // ones whose x[i..i+3] straddle frames 9 and 10); the L1 norm keeps the magnitudes.
    auto jerk = max_joint_jerk(step(20, 10, 1.0));
    ASSERT_EQ(jerk.size(), 17u);
    for (int i = 0; i < 17; ++i) {
        const double expected = i == 7 || i == 9 ? 1.0 : i == 8 ? 2.0 : 0.0;
        EXPECT_NEAR(jerk[i], expected, kTol) << i;
    }
}

TEST(MaxJointJerk, OneFrameGlitchGivesOneThreeThreeOne) {
    // A spike at frame 10 alone (an impulse) has third difference +1, -3, +3, -1 on jerk frames
    // 7..10; a 0.1 m glitch scales it.
    auto p    = track(20, {[](int t) { return Vec3{t == 10 ? 0.1 : 0.0, 0, 0}; }});
    auto jerk = max_joint_jerk(p);
    for (int i = 0; i < 17; ++i) {
        const double expected = i == 7 || i == 10 ? 0.1 : i == 8 || i == 9 ? 0.3 : 0.0;
        EXPECT_NEAR(jerk[i], expected, kTol) << i;
    }
}

TEST(MaxJointJerk, FourFramesGiveOneJerkFrameAndFewerAreRejected) {
    auto p = track(4, {[](int t) { return Vec3{static_cast<double>(t) * t * t, 0, 0}; }});
    EXPECT_EQ(max_joint_jerk(p), (std::vector<double>{6.0}));
    EXPECT_EQ(bad_field([] { max_joint_jerk(step(3, 1, 1.0)); }), "joints");
    EXPECT_EQ(bad_field([] { max_joint_jerk(JointPositions(10, 0)); }), "joints");
    JointPositions short_buffer(10, 2);
    short_buffer.xyz.pop_back();
    EXPECT_EQ(bad_field([&] { max_joint_jerk(short_buffer); }), "joints");
}

TEST(JerkWindow, EvenWindowStartsHalfAWindowBeforeTheJoin) {
    // Window 8 at join 10: jerk frames 6..13; the step's 1, 2, 1 sit on frames 7, 8, 9.
    auto w = jerk_window(step(20, 10, 1.0), 10, 8);
    ASSERT_EQ(w.size(), 8u);
    const std::vector<double> expected{0, 1, 2, 1, 0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(w[k], expected[k], kTol) << k;
}

TEST(JerkWindow, OddWindowStartsAtJoinMinusHalfRoundedDown) {
    // Window 5 at join 10: jerk frames 8..12.
    auto w = jerk_window(step(20, 10, 1.0), 10, 5);
    const std::vector<double> expected{2, 1, 0, 0, 0};
    ASSERT_EQ(w.size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(w[k], expected[k], kTol) << k;
}

TEST(JerkWindow, FramesOutsideTheClipAreNaN) {
    // Join 2, window 8: jerk frames -2..5, the first two do not exist. The step at frame 2 shows on
    // frames 0 (x[0..3] = 0, 0, 1, 1: -2) and 1 (+1); frame -1 would hold the first +1.
    auto head = jerk_window(step(20, 2, 1.0), 2, 8);
    ASSERT_EQ(head.size(), 8u);
    EXPECT_TRUE(std::isnan(head[0]));
    EXPECT_TRUE(std::isnan(head[1]));
    const std::vector<double> head_rest{2, 1, 0, 0, 0, 0};
    for (int k = 2; k < 8; ++k) EXPECT_NEAR(head[k], head_rest[k - 2], kTol) << k;

    // Join 18 of 20 frames: jerk frames 14..21, of which 14..16 exist (T - 3 = 17 frames).
    auto tail = jerk_window(step(20, 18, 1.0), 18, 8);
    const std::vector<double> tail_valid{0, 1, 2};
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(tail[k], tail_valid[k], kTol) << k;
    for (int k = 3; k < 8; ++k) EXPECT_TRUE(std::isnan(tail[k])) << k;
}

TEST(JerkWindow, BadJoinWindowOrClipThrows) {
    auto p = step(20, 10, 1.0);
    EXPECT_EQ(bad_field([&] { jerk_window(p, 10, 0); }), "window");
    EXPECT_EQ(bad_field([&] { jerk_window(p, 10, -4); }), "window");
    EXPECT_EQ(bad_field([&] { jerk_window(p, 0, 8); }), "join");
    EXPECT_EQ(bad_field([&] { jerk_window(p, 20, 8); }), "join");
    EXPECT_EQ(bad_field([&] { jerk_window(p, -1, 8); }), "join");
    EXPECT_EQ(bad_field([&] { jerk_window(p, 19, 1); }), "no error");
    EXPECT_EQ(bad_field([&] { jerk_window(step(3, 1, 1.0), 1, 4); }), "joints");
}

TEST(JerkCurve, MatchesFlowMDMsCropOfTheTransition) {
    // FlowMDM crops motion frames [join - L/2, join - L/2 + L) and takes their jerk: L - 3 frames.
    const int join = 17, L = 10;
    auto p = track(40, {
                           [](int t) {
                               return Vec3{std::sin(0.3 * t), 0.1 * t, std::cos(0.2 * t)};
                           },
                           [](int t) {
                               return Vec3{t >= 17 ? 0.4 : 0.0, std::sin(0.5 * t), 0.0};
                           },
                       });
    JointPositions crop(L, p.n_joints);
    for (int t = 0; t < L; ++t)
        for (int j = 0; j < p.n_joints; ++j) crop.set(t, j, p.at(join - L / 2 + t, j));
    auto expected = max_joint_jerk(crop);
    auto curve    = jerk_curve(p, join - L / 2, L - 3);
    ASSERT_EQ(curve.size(), expected.size());
    for (size_t k = 0; k < curve.size(); ++k) EXPECT_EQ(curve[k], expected[k]) << k;  // same arithmetic
    EXPECT_EQ(bad_field([&] { jerk_curve(p, 0, 0); }), "window");
}

TEST(SummarizeJerk, MeanPeakAndAreaOfTwoKnownCurves) {
    // Window 4 from join - 2. A: unit step at join 10 -> jerk frames 8..11 = [2, 1, 0, 0].
    // B: step of 3 at join 6 -> frames 4..7 = [6, 3, 0, 0]. Mean [4, 2, 0, 0]; PJ 4;
    // AUJ against 0.5 = 3.5 + 1.5 + 0.5 + 0.5 = 6.
    auto a = step(20, 10, 1.0);
    auto b = step(12, 6, 3.0);
    auto s = summarize_jerk({{&a, 10}, {&b, 6}}, 4, 0.5);
    const std::vector<double> mean{4, 2, 0, 0};
    ASSERT_EQ(s.mean_curve.size(), 4u);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(s.mean_curve[k], mean[k], kTol) << k;
    EXPECT_NEAR(s.peak_jerk, 4.0, kTol);
    EXPECT_NEAR(s.area_under_jerk, 6.0, kTol);
}

TEST(SummarizeJerk, ClippedFramesAreSkippedInTheMean) {
    // C: unit step at join 1, window 4 -> frames -1..2 = [NaN, 1, 0, 0] (frame 0 is x = 0, 1, 1, 1).
    // With A ([2, 1, 0, 0]) the first frame averages A alone: [2, 1, 0, 0]; PJ 2; AUJ(0.5) = 3.
    auto a = step(20, 10, 1.0);
    auto c = step(12, 1, 1.0);
    auto s = summarize_jerk({{&a, 10}, {&c, 1}}, 4, 0.5);
    const std::vector<double> mean{2, 1, 0, 0};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(s.mean_curve[k], mean[k], kTol) << k;
    EXPECT_NEAR(s.peak_jerk, 2.0, kTol);
    EXPECT_NEAR(s.area_under_jerk, 3.0, kTol);

    // C alone: the first frame has no curve, stays NaN, and counts in neither PJ nor AUJ.
    auto alone = summarize_jerk({{&c, 1}}, 4, 0.5);
    EXPECT_TRUE(std::isnan(alone.mean_curve[0]));
    EXPECT_NEAR(alone.peak_jerk, 1.0, kTol);
    EXPECT_NEAR(alone.area_under_jerk, 0.5 + 0.5 + 0.5, kTol);
}

TEST(SummarizeJerk, CurvesOfDifferentLengthsOrNoJoinsAreRejected) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto all_nan     = summarize_jerk_curves({{nan, nan}}, 0.1);
    EXPECT_TRUE(std::isnan(all_nan.peak_jerk));
    EXPECT_TRUE(std::isnan(all_nan.area_under_jerk));
    EXPECT_EQ(bad_field([] { summarize_jerk_curves({{1, 2}, {1}}, 0); }), "window");
    EXPECT_EQ(bad_field([] { summarize_jerk_curves({}, 0); }), "joins");
    EXPECT_EQ(bad_field([] { summarize_jerk({}, 4, 0); }), "joins");
    EXPECT_EQ(bad_field([] { summarize_jerk({{nullptr, 3}}, 4, 0); }), "joins");
}

TEST(JoinStep, MeanOverJointsOfTheStepAcrossTheJoin) {
    // At join 5 joint 0 moves (0.3, 0.4, 0) = 0.5 m and joint 1 (0, 0, 0.1) = 0.1 m: mean 0.3.
    auto p = track(10, {
                           [](int t) {
                               return t >= 5 ? Vec3{0.3, 1.4, 0} : Vec3{0, 1, 0};
                           },
                           [](int t) {
                               return t >= 5 ? Vec3{1, 0, 0.1} : Vec3{1, 0, 0};
                           },
                       });
    EXPECT_NEAR(join_step(p, 5), 0.3, kTol);
    EXPECT_NEAR(join_step(p, 4), 0.0, kTol);
    EXPECT_EQ(bad_field([&] { join_step(p, 0); }), "join");
    EXPECT_EQ(bad_field([&] { join_step(p, 10); }), "join");
}

TEST(MedianFrameStep, OddAndEvenCounts) {
    // Steps 0.1, 0.2, 0.3, 1.0: median (0.2 + 0.3) / 2 = 0.25. One more step of 0.05 (five steps):
    // sorted 0.05, 0.1, 0.2, 0.3, 1.0 -> 0.2. The 1.0 m outlier moves neither.
    const std::vector<double> x{0, 0.1, 0.3, 0.6, 1.6, 1.65};
    auto at = [&](int n) { return track(n, {[&](int t) { return Vec3{x[t], 0, 0}; }}); };
    EXPECT_NEAR(median_frame_step(at(5)), 0.25, kTol);
    EXPECT_NEAR(median_frame_step(at(6)), 0.2, kTol);
    EXPECT_NEAR(median_frame_step(at(2)), 0.1, kTol);
    EXPECT_EQ(bad_field([&] { median_frame_step(at(1)); }), "joints");
}

TEST(PoseDistance, MeanJointDistanceBetweenTwoClips) {
    // a[2] - b[0]: joint 0 differs by (1, 2, 2) = 3 m, joint 1 not at all: mean 1.5.
    auto a = track(3, {[](int t) { return Vec3{1.0 + t, 2, 2}; }, [](int) { return Vec3{5, 5, 5}; }});
    auto b = track(1, {[](int) { return Vec3{2, 0, 0}; }, [](int) { return Vec3{5, 5, 5}; }});
    EXPECT_NEAR(pose_distance(a, 2, b, 0), 1.5, kTol);
    EXPECT_NEAR(pose_distance(a, 0, a, 0), 0.0, kTol);
    EXPECT_EQ(bad_field([&] { pose_distance(a, 3, b, 0); }), "ta");
    EXPECT_EQ(bad_field([&] { pose_distance(a, 0, b, -1); }), "tb");
    EXPECT_EQ(bad_field([&] { pose_distance(a, 0, step(2, 1, 1.0), 0); }), "b");
}

// Three joints over 8 + 1 frames; the last frame is the first translated by (1.5, 0, -0.75) in XZ.
JointPositions walking_cycle() {
    const std::vector<Vec3> pose{{0.1, 0.9, 0.2}, {0.3, 0.5, -0.1}, {-0.2, 0.05, 0.4}};
    JointPositions p(9, 3);
    for (int t = 0; t < 9; ++t)
        for (int j = 0; j < 3; ++j) {
            const double s = t / 8.0;
            // Inside the cycle the pose changes; only the last frame must close the loop.
            const Vec3 wobble =
                t == 0 || t == 8 ? Vec3{} : Vec3{0.1 * std::sin(t + j), 0.05 * std::cos(t), 0};
            p.set(t, j, pose[j] + Vec3{1.5 * s, 0, -0.75 * s} + wobble);
        }
    return p;
}

TEST(LoopSeamError, TranslatedCopyHasNoSeam) {
    EXPECT_NEAR(loop_seam_error(walking_cycle()), 0.0, kTol);
}

TEST(LoopSeamError, PoseAndHeightChangesCountButDriftDoesNot) {
    // Joint 1 off by (0, 0.3, 0.4) = 0.5 m: mean over 3 joints 0.5 / 3.
    auto pose = walking_cycle();
    pose.set(8, 1, pose.at(8, 1) + Vec3{0, 0.3, 0.4});
    EXPECT_NEAR(loop_seam_error(pose), 0.5 / 3, kTol);

    // The root 0.3 m higher: y is not part of the drift, so it counts: 0.3 / 3.
    auto lifted = walking_cycle();
    lifted.set(8, 0, lifted.at(8, 0) + Vec3{0, 0.3, 0});
    EXPECT_NEAR(loop_seam_error(lifted), 0.1, kTol);

    // The root alone 0.2 m further in x: the drift follows the root, so the root matches and the
    // other two joints are 0.2 m behind: (0 + 0.2 + 0.2) / 3.
    auto root_ahead = walking_cycle();
    root_ahead.set(8, 0, root_ahead.at(8, 0) + Vec3{0.2, 0, 0});
    EXPECT_NEAR(loop_seam_error(root_ahead), 0.4 / 3, kTol);

    EXPECT_EQ(bad_field([] { loop_seam_error(step(1, 0, 0)); }), "cycle");
}

TEST(RootSpeed, StraightPathAtConstantSpeedIgnoresHeight) {
    // 0.05 m per frame in XZ (0.03, 0.04) with a bobbing y: 20 steps at 20 fps = 1 s, 1 m: 1 m/s.
    auto p = track(21, {[](int t) {
                            return Vec3{0.03 * t, 0.9 + 0.05 * std::sin(t), 0.04 * t};
                        },
                        [](int) {
                            return Vec3{7, 7, 7};
                        }});
    EXPECT_NEAR(root_speed(p, 20), 1.0, kTol);
    EXPECT_NEAR(root_speed(p, 30), 1.5, kTol);
}

TEST(RootSpeed, CountsPathLengthNotDisplacement) {
    // Out 5 steps of 0.1 m and back: 1 m in 10 frames = 0.5 s at 20 fps: 2 m/s, displacement 0.
    auto p = track(11, {[](int t) { return Vec3{0.1 * (t <= 5 ? t : 10 - t), 0, 0}; }});
    EXPECT_NEAR(root_speed(p, 20), 2.0, kTol);
    EXPECT_EQ(bad_field([&] { root_speed(p, 0); }), "fps");
    EXPECT_EQ(bad_field([&] { root_speed(p, -20); }), "fps");
    EXPECT_EQ(bad_field([&] { root_speed(p, std::numeric_limits<double>::infinity()); }), "fps");
    EXPECT_EQ(bad_field([] { root_speed(step(1, 0, 0), 20); }), "joints");
}

// A foot (joint 1 of 2) on the ground at 0.02 m over 10 frames (9 pairs) that moves `dx[p]` in x
// and `dx[p] * 0.75` in z over pair p, so its horizontal displacement is 1.25 dx[p].
JointPositions foot_track(const std::vector<double>& dx) {
    JointPositions p(10, 2);
    Vec3 foot{0, 0.02, 0};
    for (int t = 0; t < 10; ++t) {
        p.set(t, 0, {0, 0.9, 0});
        p.set(t, 1, foot);
        if (t < 9) foot += Vec3{dx[t], 0, 0.75 * dx[t]};
    }
    return p;
}

TEST(FootSkatingRatio, PlainDefinitionCountsGroundedPairsFasterThanTheThreshold) {
    // 0.04 m/frame over pairs 2..5 (4 of 9), still otherwise; 0.016 m/frame is below 0.025.
    auto slide = foot_track({0, 0, 0.032, 0.032, 0.032, 0.032, 0, 0, 0});
    EXPECT_NEAR(foot_skating_ratio(slide, {1}, 0.05, 0.025, 1), 4.0 / 9, kTol);
    auto slow = foot_track({0, 0, 0.0128, 0.0128, 0.0128, 0.0128, 0, 0, 0});
    EXPECT_NEAR(foot_skating_ratio(slow, {1}, 0.05, 0.025, 1), 0.0, kTol);
    // The pelvis (joint 0) never slides; listing it changes nothing.
    EXPECT_NEAR(foot_skating_ratio(slide, {0, 1}, 0.05, 0.025, 1), 4.0 / 9, kTol);

    // Lifting the foot to 0.1 m at frame 4 breaks contact for pairs 3 and 4: 2 of 9 left.
    auto lifted = slide;
    lifted.set(4, 1, lifted.at(4, 1) + Vec3{0, 0.08, 0});
    EXPECT_NEAR(foot_skating_ratio(lifted, {1}, 0.05, 0.025, 1), 2.0 / 9, kTol);
    // A higher contact threshold lets it count again.
    EXPECT_NEAR(foot_skating_ratio(lifted, {1}, 0.15, 0.025, 1), 4.0 / 9, kTol);
}

TEST(FootSkatingRatio, EitherFootCountsAPairOnce) {
    // Left foot slides over pairs 0..1, right over pairs 1..2: pairs 0, 1, 2 skate, 3 of 9.
    JointPositions p(10, 2);
    for (int t = 0; t < 10; ++t) {
        p.set(t, 0, {0.04 * std::min(t, 2), 0.01, 0});
        p.set(t, 1, {0.5, 0.01, 0.04 * std::clamp(t - 1, 0, 2)});
    }
    EXPECT_NEAR(foot_skating_ratio(p, {0, 1}, 0.05, 0.025, 1), 3.0 / 9, kTol);
    EXPECT_NEAR(foot_skating_ratio(p, {0}, 0.05, 0.025, 1), 2.0 / 9, kTol);
}

TEST(FootSkatingRatio, FivePairWindowDropsOneFrameSpikesAndIsZeroPadded) {
    // A single 0.1 m pair: over the threshold itself, but its 5-pair mean is 0.02 m.
    std::vector<double> spike(9, 0.0);
    spike[4] = 0.08;  // 1.25 * 0.08 = 0.1 m
    EXPECT_NEAR(foot_skating_ratio(foot_track(spike), {1}, 0.05, 0.025, 1), 1.0 / 9, kTol);
    EXPECT_NEAR(foot_skating_ratio(foot_track(spike), {1}), 0.0, kTol);

    // A steady 0.04 m/frame slide over the whole clip: the window is padded with zeros, so pairs 0
    // and 8 average 3 * 0.04 / 5 = 0.024 (< 0.025) and drop out, pairs 1 and 7 average 0.032: 7 of 9.
    const auto steady = foot_track(std::vector<double>(9, 0.032));
    EXPECT_NEAR(foot_skating_ratio(steady, {1}), 7.0 / 9, kTol);
    EXPECT_NEAR(foot_skating_ratio(steady, {1}, 0.05, 0.025, 1), 1.0, kTol);
}

TEST(FootSkatingRatio, BadArgumentsThrow) {
    auto p = foot_track(std::vector<double>(9, 0.0));
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {}); }), "foot_joints");
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {2}); }), "foot_joints");
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {-1}); }), "foot_joints");
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {1}, 0.05, -0.1); }), "velocity");
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {1}, std::nan(""), 0.025); }), "height");
    EXPECT_EQ(bad_field([&] { foot_skating_ratio(p, {1}, 0.05, 0.025, 0); }), "avg_window");
    EXPECT_EQ(bad_field([] { foot_skating_ratio(step(1, 0, 0), {0}); }), "joints");
}

}  // namespace
}  // namespace phasefusion::eval
