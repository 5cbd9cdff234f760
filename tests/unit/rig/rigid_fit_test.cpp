#include "motion/rigid_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "rig_test_motion.h"

namespace phasefusion::rig {
namespace {
using motion::JointPositions;

TEST(RigidFit, ReproducesARigidMotion) {
    const auto& sk           = motion::t2m_skeleton();
    const JointPositions in  = motion::forward_kinematics(testing::gliding_figure(30, 0.02, 0.02), sk);
    const JointPositions out = motion::rigid_joints(in, sk);
    for (size_t i = 0; i < in.xyz.size(); ++i) EXPECT_NEAR(out.xyz[i], in.xyz[i], 1e-12);
}

TEST(RigidFit, StretchingBonesComeOutWithConstantMeanLengths) {
    const auto& sk    = motion::t2m_skeleton();
    JointPositions in = motion::forward_kinematics(testing::gliding_figure(40, 0.02, 0.02), sk);
    // Every joint but the root jitters by up to 2 cm: bone lengths wander by centimetres.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.02, 0.02);
    for (int t = 0; t < in.n_frames; ++t)
        for (int j = 1; j < in.n_joints; ++j)
            in.set(t, j, in.at(t, j) + motion::Vec3{u(rng), u(rng), u(rng)});
    const JointPositions out = motion::rigid_joints(in, sk);
    for (int j = 1; j < sk.n_joints(); ++j) {
        double lo = 1e9, hi = 0, mean = 0;
        for (int t = 0; t < in.n_frames; ++t) {
            const double l = testing::bone_length(out, t, j);
            lo = std::min(lo, l), hi = std::max(hi, l);
            mean += testing::bone_length(in, t, j) / in.n_frames;
        }
        EXPECT_LT(hi - lo, 1e-12) << sk.joint_names[j];
        // The mean length of the input's bone; a child of the pelvis or spine3 keeps frame 0's offset.
        const int p            = sk.parents[j];
        const bool multi_child = p == 0 || p == 9;
        EXPECT_NEAR(lo, multi_child ? testing::bone_length(in, 0, j) : mean, 1e-9) << sk.joint_names[j];
    }
    // Single-child bones point where the input's do.
    for (int t = 0; t < in.n_frames; ++t) {
        const motion::Vec3 a = motion::normalize(in.at(t, 4) - in.at(t, 1));
        const motion::Vec3 b = motion::normalize(out.at(t, 4) - out.at(t, 1));
        EXPECT_NEAR(motion::dot(a, b), 1.0, 1e-9);
    }
}

}  // namespace
}  // namespace phasefusion::rig
