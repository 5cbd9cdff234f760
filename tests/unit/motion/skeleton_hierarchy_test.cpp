#include "motion/skeleton_hierarchy.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "core/error.h"
#include "motion/euler.h"

namespace phasefusion::motion {
namespace {

SkeletonHierarchy chain() {
    SkeletonHierarchy s;
    s.names   = {"root", "a", "b", "c"};
    s.parents = {-1, 0, 1, 0};
    s.offsets = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
    return s;
}

TEST(SkeletonHierarchy, FindsJointsAndValidates) {
    SkeletonHierarchy s = chain();
    EXPECT_EQ(s.find("b"), 2);
    EXPECT_EQ(s.find("nope"), -1);
    EXPECT_NO_THROW(s.validate());
    s.parents[2] = 3;  // child before parent
    try {
        s.validate();
        FAIL() << "expected an Internal error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Internal);
    }
}

TEST(SkeletonHierarchy, RestPoseAddsOffsets) {
    JointPositions p = rest_positions(chain());
    ASSERT_EQ(p.n_frames, 1);
    EXPECT_DOUBLE_EQ(p.at(0, 2).x, 1);
    EXPECT_DOUBLE_EQ(p.at(0, 2).y, 2);
    EXPECT_DOUBLE_EQ(p.at(0, 3).z, 3);
}

TEST(SkeletonHierarchy, ForwardKinematicsKnownValues) {
    SkeletonHierarchy s = chain();
    // Root at (10, 0, 0) turned 90 degrees about Z; joint a bent 90 degrees about Z again.
    std::vector<Vec3> root = {{10, 0, 0}};
    std::vector<Quat> rot  = {axis_rotation(2, 90), axis_rotation(2, 90), Quat{}, Quat{}};
    FKResult fk            = forward_kinematics(s, make_local_motion(s, root, rot), true);
    auto near              = [](Vec3 a, Vec3 b) { return norm(a - b) < 1e-12; };
    EXPECT_TRUE(near(fk.positions.at(0, 0), {10, 0, 0}));
    EXPECT_TRUE(near(fk.positions.at(0, 1), {10, 1, 0}));   // (1,0,0) turned to +Y
    EXPECT_TRUE(near(fk.positions.at(0, 2), {10, -1, 0}));  // (0,2,0) turned 180 degrees
    EXPECT_TRUE(near(fk.positions.at(0, 3), {10, 0, 3}));   // Z is the rotation axis
    ASSERT_EQ(fk.global_rotations.size(), 4u);
    Vec3 x = qrot(fk.global_rotations[2], {1, 0, 0});
    EXPECT_TRUE(near(x, {-1, 0, 0}));
    EXPECT_TRUE(forward_kinematics(s, make_local_motion(s, root, rot)).global_rotations.empty());
}

// Reference: global 4x4-style matrices accumulated with plain matrix products.
TEST(SkeletonHierarchy, MatchesNaiveMatrixFK) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> angle(-180, 180), u(-1, 1);
    SkeletonHierarchy s;
    for (int j = 0; j < 30; ++j) {
        s.names.push_back("j" + std::to_string(j));
        s.parents.push_back(j == 0 ? -1 : static_cast<int>(rng() % j));
        s.offsets.push_back({u(rng), u(rng), u(rng)});
    }
    const int n_frames = 5;
    LocalMotion local(n_frames, 30);
    for (int t = 0; t < n_frames; ++t)
        for (int j = 0; j < 30; ++j) {
            local.rotations[local.index(t, j)] =
                euler_to_quat(EulerOrder::ZYX, {angle(rng), angle(rng), angle(rng)});
            local.translations[local.index(t, j)] = j == 0 ? Vec3{u(rng), u(rng), u(rng)} : s.offsets[j];
        }
    FKResult fk = forward_kinematics(s, local, true);
    for (int t = 0; t < n_frames; ++t) {
        std::vector<Mat3> g(30);
        std::vector<Vec3> p(30);
        for (int j = 0; j < 30; ++j) {
            Mat3 r = quat_to_matrix(local.rotations[local.index(t, j)]);
            Vec3 o = local.translations[local.index(t, j)];
            if (s.parents[j] < 0) {
                g[j] = r;
                p[j] = o;
                continue;
            }
            const Mat3& gp = g[s.parents[j]];
            Mat3 m{};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    for (int k = 0; k < 3; ++k) m[a][b] += gp[a][k] * r[k][b];
            g[j] = m;
            p[j] = p[s.parents[j]] + Vec3{gp[0][0] * o.x + gp[0][1] * o.y + gp[0][2] * o.z,
                                          gp[1][0] * o.x + gp[1][1] * o.y + gp[1][2] * o.z,
                                          gp[2][0] * o.x + gp[2][1] * o.y + gp[2][2] * o.z};
        }
        for (int j = 0; j < 30; ++j) {
            EXPECT_LT(norm(fk.positions.at(t, j) - p[j]), 1e-12);
            Mat3 fg = quat_to_matrix(fk.global_rotations[local.index(t, j)]);
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) EXPECT_NEAR(fg[a][b], g[j][a][b], 1e-12);
        }
    }
}

TEST(SkeletonHierarchy, BoneLengthsStayRigid) {
    SkeletonHierarchy s = chain();
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> angle(-180, 180);
    std::vector<Vec3> root;
    std::vector<Quat> rot;
    for (int t = 0; t < 20; ++t) {
        root.push_back({angle(rng), angle(rng), angle(rng)});
        for (int j = 0; j < 4; ++j)
            rot.push_back(euler_to_quat(EulerOrder::XYZ, {angle(rng), angle(rng), angle(rng)}));
    }
    JointPositions p = forward_kinematics(s, make_local_motion(s, root, rot)).positions;
    for (int t = 0; t < 20; ++t)
        for (int j = 1; j < 4; ++j)
            EXPECT_NEAR(norm(p.at(t, j) - p.at(t, s.parents[j])), norm(s.offsets[j]), 1e-12);
}

}  // namespace
}  // namespace phasefusion::motion
