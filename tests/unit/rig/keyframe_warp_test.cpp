// Key poses (rig/keyframe_warp.h): met exactly at their frames, placed on the take's root and
// heading, the motion untouched beyond the window, the skeleton rigid throughout.
#include "rig/keyframe_warp.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "motion/facing.h"
#include "motion/rigid_fit.h"
#include "rig_test_motion.h"

namespace phasefusion::rig {
namespace {

constexpr double kFps = 20;

// The gliding figure with both arms raised and the pelvis 10 cm lower, turned to face +X and
// standing 7 m away: what a key pose from another take looks like.
KeyPose arms_up_key(int frame) {
    motion::RigidFit fit = testing::gliding_figure(1, 0.0, 0.0);
    const motion::Vec3 y{0, 1, 0};
    const motion::Vec3 z{0, 0, 1};
    fit.rotation(0, 16) = motion::qaxis_angle(z, 2.8);  // both hanging arms swung up over the head
    fit.rotation(0, 17) = motion::qaxis_angle(z, -2.8);
    for (int j : {18, 20}) fit.rotation(0, j) = fit.rotation(0, 16);
    for (int j : {19, 21}) fit.rotation(0, j) = fit.rotation(0, 17);
    const motion::Quat turn = motion::qaxis_angle(y, M_PI / 2);
    for (auto& q : fit.global) q = motion::qmul(turn, q);
    fit.root[0] = fit.root[0] + motion::Vec3{7, -0.1, -3};
    KeyPose key;
    key.frame = frame;
    key.pose  = motion::forward_kinematics(fit, motion::t2m_skeleton());
    return key;
}

motion::JointPositions walker() {
    return motion::forward_kinematics(testing::gliding_figure(100, 0.06, 0.0), motion::t2m_skeleton());
}

TEST(KeyframeWarp, ThePoseIsMetAtItsFrameOnTheTakesRootAndHeading) {
    const motion::JointPositions w      = walker();
    const KeyPose key                   = arms_up_key(50);
    const motion::JointPositions m      = meet_key_poses_rigid(w, {key}, kFps, rest_of_key_pose(key));
    const motion::JointPositions placed = place_key_pose(key.pose, w, 50);
    double worst                        = 0;
    for (int j = 0; j < 22; ++j) worst = std::max(worst, motion::norm(m.at(50, j) - placed.at(0, j)));
    EXPECT_LT(worst, 1e-6);
    // Placed: the take's root xz, the key's own height, the take's facing.
    EXPECT_NEAR(placed.at(0, 0).x, w.at(50, 0).x, 1e-9);
    EXPECT_NEAR(placed.at(0, 0).z, w.at(50, 0).z, 1e-9);
    EXPECT_NEAR(placed.at(0, 0).y, key.pose.at(0, 0).y, 1e-9);
    EXPECT_NEAR(motion::facing_angles(placed.xyz, 1, 22)[0], motion::facing_angles(w.xyz, 100, 22)[50], 1e-9);
    // The arms are up at the key: wrists above the head.
    EXPECT_GT(m.at(50, 20).y, m.at(50, 15).y);
}

TEST(KeyframeWarp, BeyondTheWindowNothingMovesAndBonesStayRigid) {
    const motion::JointPositions w = walker();
    const KeyPose key              = arms_up_key(50);
    const KeyframeWarp o;
    const motion::JointPositions m = meet_key_poses_rigid(w, {key}, kFps, rest_of_key_pose(key), o);
    const int window               = static_cast<int>(o.window_s * kFps);
    for (int t : {0, 10, 50 - window - 1, 50 + window + 1, 99})
        for (int j = 0; j < 22; ++j) EXPECT_LT(motion::norm(m.at(t, j) - w.at(t, j)), 1e-6) << t << " " << j;
    for (int t = 0; t < 100; ++t)
        for (int j = 1; j < 22; ++j)
            ASSERT_NEAR(testing::bone_length(m, t, j), testing::bone_length(m, 0, j), 1e-9) << t << " " << j;
    // Smooth: no frame-to-frame step of the wrist larger than a few times its largest in the walk.
    double step = 0;
    for (int t = 1; t < 100; ++t) step = std::max(step, motion::norm(m.at(t, 20) - m.at(t - 1, 20)));
    EXPECT_LT(step, 0.2);
}

TEST(KeyframeWarp, PositionsAreMetExactlyWithoutTheCleanup) {
    const motion::JointPositions w      = walker();
    const KeyPose key                   = arms_up_key(30);
    const motion::JointPositions m      = meet_key_poses(w, {key}, kFps);
    const motion::JointPositions placed = place_key_pose(key.pose, w, 30);
    for (int j = 0; j < 22; ++j) EXPECT_LT(motion::norm(m.at(30, j) - placed.at(0, j)), 1e-9);
    for (int j = 0; j < 22; ++j) EXPECT_LT(motion::norm(m.at(0, j) - w.at(0, j)), 1e-12);
}

TEST(KeyframeWarp, TwoKeysAreBothMetAndBadKeysAreRefused) {
    const motion::JointPositions w = walker();
    const KeyPose a = arms_up_key(40), b = arms_up_key(48);
    const motion::JointPositions m = meet_key_poses_rigid(w, {a, b}, kFps, rest_of_key_pose(a));
    for (const KeyPose& k : {a, b}) {
        const motion::JointPositions placed = place_key_pose(k.pose, m, k.frame);
        for (int j = 0; j < 22; ++j) EXPECT_LT(motion::norm(m.at(k.frame, j) - placed.at(0, j)), 1e-6);
    }
    EXPECT_THROW((void)meet_key_poses(w, {arms_up_key(100)}, kFps), Error);
    EXPECT_THROW((void)meet_key_poses(w, {a, arms_up_key(40)}, kFps), Error);
}

}  // namespace
}  // namespace phasefusion::rig
