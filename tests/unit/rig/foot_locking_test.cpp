#include "rig/foot_locking.h"

#include <gtest/gtest.h>

#include "rig_test_motion.h"

namespace phasefusion::rig {
namespace {
using motion::JointPositions;

constexpr int kLeftAnkleJoint = 7, kLeftToeJoint = 10;

FootContacts left_foot_down(int n, int first, int end) {
    FootContacts c{n, std::vector<uint8_t>(static_cast<size_t>(n) * kContactChannels, 0)};
    for (int t = first; t < end; ++t) c.set(t, kLeftAnkle, true), c.set(t, kLeftToe, true);
    return c;
}

// The heights the synthetic figure's left foot has while it touches: no floor to remove.
FootLocking matching_heights(const JointPositions& p) {
    FootLocking o;
    o.toe_contact_height   = p.at(0, kLeftToeJoint).y;
    o.ankle_contact_height = p.at(0, kLeftAnkleJoint).y;
    o.ankle_floor          = 0;  // the figure's ankle sits lower than a real one
    return o;
}

TEST(FootLocking, ASlidingFootEndsPinned) {
    const auto& sk = motion::t2m_skeleton();
    // 1 s at 20 fps, the pelvis at 0.3 m/s: the raw left foot slides 30 cm during its contact.
    const JointPositions raw = motion::forward_kinematics(testing::gliding_figure(40, 0.015, 0.02), sk);
    const FootContacts c     = left_foot_down(40, 10, 30);
    const FootLocking o      = matching_heights(raw);
    const LockedFeet out     = lock_feet(raw, c, 20, o);
    const motion::Vec3 pin   = out.joints.at(10, kLeftAnkleJoint);
    for (int t = 10; t < 30; ++t) {
        const motion::Vec3 a = out.joints.at(t, kLeftAnkleJoint);
        EXPECT_NEAR(a.x, pin.x, 1e-9) << t;
        EXPECT_NEAR(a.z, pin.z, 1e-9) << t;
        EXPECT_NEAR(a.y, o.ankle_contact_height, 1e-9) << t;
        const motion::Vec3 toe = out.joints.at(t, kLeftToeJoint);
        EXPECT_NEAR(motion::norm(toe - out.joints.at(10, kLeftToeJoint)), 0.0, 1e-9) << t;
    }
    // Pinned where the raw ankle was on average over the contact.
    double mean_z = 0;
    for (int t = 10; t < 30; ++t) mean_z += raw.at(t, kLeftAnkleJoint).z / 20;
    EXPECT_NEAR(pin.z, mean_z, 1e-9);
    // Every bone keeps its length, the pelvis moves as before (the leg reached: nothing lowered).
    for (int t = 0; t < 40; ++t) {
        for (int j = 1; j < 22; ++j)
            EXPECT_NEAR(testing::bone_length(out.joints, t, j), testing::bone_length(raw, t, j), 1e-9);
        EXPECT_NEAR(motion::norm(out.joints.at(t, 0) - raw.at(t, 0)), 0.0, 1e-9);
        EXPECT_NEAR(out.pelvis_drop[t], 0.0, 1e-12);
        EXPECT_NEAR(out.floor[t], 0.0, 1e-12);
    }
    // Far from the contact (beyond the 0.4 s easing: 8 frames) the foot is where it was; the right
    // foot never moves.
    ASSERT_DOUBLE_EQ(o.swing_s, 0.4);
    for (int t : {0, 1, 38, 39})
        EXPECT_NEAR(motion::norm(out.joints.at(t, kLeftAnkleJoint) - raw.at(t, kLeftAnkleJoint)), 0.0, 1e-9);
    for (int t = 0; t < 40; ++t)
        for (int j : {2, 5, 8, 11}) EXPECT_NEAR(motion::norm(out.joints.at(t, j) - raw.at(t, j)), 0.0, 1e-9);
    // Eased in and out: no frame-to-frame step of the ankle beyond the pin's offset (up to 15 cm)
    // spread over the easing window (smoothstep's steepest is 1.5x the mean) plus the body's motion.
    for (int t = 1; t < 40; ++t)
        EXPECT_LT(motion::norm(out.joints.at(t, kLeftAnkleJoint) - out.joints.at(t - 1, kLeftAnkleJoint)),
                  0.075)
            << t;
}

TEST(FootLocking, AFloatingFigureIsPutOnTheFloorAndItsToesNeverGoBelowIt) {
    const auto& sk = motion::t2m_skeleton();
    // Standing still 11 cm above where the left foot touches, the left foot down the whole time.
    const JointPositions raw = motion::forward_kinematics(testing::gliding_figure(30, 0.0, 0.13), sk);
    const FootContacts c     = left_foot_down(30, 0, 30);
    FootLocking o;
    o.toe_contact_height   = raw.at(0, kLeftToeJoint).y - 0.11;
    o.ankle_contact_height = raw.at(0, kLeftAnkleJoint).y - 0.11;
    o.ankle_floor          = 0;
    const LockedFeet out   = lock_feet(raw, c, 20, o);
    for (int t = 0; t < 30; ++t) {
        EXPECT_NEAR(out.floor[t], 0.11, 1e-9);
        EXPECT_NEAR(out.joints.at(t, kLeftToeJoint).y, o.toe_contact_height, 1e-9);
        EXPECT_NEAR(out.joints.at(t, 0).y, raw.at(t, 0).y - 0.11, 1e-9);
        for (int j = 0; j < 22; ++j) EXPECT_GE(out.joints.at(t, j).y, o.toe_floor - 1e-12);
    }
}

TEST(FootLocking, APinOutOfReachLowersThePelvisSmoothly) {
    const auto& sk = motion::t2m_skeleton();
    // The pelvis glides 1.2 m/s: with the left foot pinned for a second the leg cannot reach.
    const JointPositions raw = motion::forward_kinematics(testing::gliding_figure(40, 0.06, 0.02), sk);
    FootLocking o            = matching_heights(raw);
    o.max_pin_travel         = 10;  // hold the pin whatever the slide
    const LockedFeet out     = lock_feet(raw, left_foot_down(40, 10, 30), 20, o);
    double most              = 0;
    for (int t = 0; t < 40; ++t) most = std::max(most, out.pelvis_drop[t]);
    EXPECT_GT(most, 0.01);
    EXPECT_LE(most, o.max_pelvis_drop + 1e-12);
    for (int t = 1; t < 40; ++t) EXPECT_LT(std::abs(out.pelvis_drop[t] - out.pelvis_drop[t - 1]), 0.5 * most);
    for (int t = 0; t < 40; ++t)
        for (int j = 1; j < 22; ++j)
            EXPECT_NEAR(testing::bone_length(out.joints, t, j), testing::bone_length(raw, t, j), 1e-9);
}

TEST(FootLocking, AContactThatSlidesTooFarIsLetGo) {
    const auto& sk = motion::t2m_skeleton();
    // 0.06 m a frame: the raw ankle passes max_pin_travel (0.3 m) after 5 frames of its contact.
    const JointPositions raw = motion::forward_kinematics(testing::gliding_figure(40, 0.06, 0.02), sk);
    const FootLocking o      = matching_heights(raw);
    ASSERT_DOUBLE_EQ(o.max_pin_travel, 0.3);
    const LockedFeet out = lock_feet(raw, left_foot_down(40, 10, 30), 20, o);
    for (int t = 0; t < 40; ++t) {
        const bool held = t >= 10 && t < 15;  // travel 0.06 (t - 10) < 0.3 (at 15 it is 0.3 and a hair)
        EXPECT_EQ(out.contacts.at(t, kLeftAnkle), held) << t;
        if (t > 10 && held) {
            EXPECT_NEAR(motion::norm(out.joints.at(t, kLeftAnkleJoint) - out.joints.at(10, kLeftAnkleJoint)),
                        0.0, 1e-9);
        }
    }
}

}  // namespace
}  // namespace phasefusion::rig
