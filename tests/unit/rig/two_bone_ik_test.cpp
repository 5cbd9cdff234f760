#include "rig/two_bone_ik.h"

#include <gtest/gtest.h>

#include <random>

namespace phasefusion::rig {
namespace {
using motion::Vec3;

// The unit normal of the plane through three points.
Vec3 plane_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
    return motion::normalize(motion::cross(b - a, c - a));
}

TEST(TwoBoneIK, ReachesEveryReachableTargetKeepingLengthsAndTheKneePlane) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1), len(0.2, 0.5), frac(0.05, 0.99);
    int solved = 0;
    for (int i = 0; i < 2000; ++i) {
        const Vec3 root{u(rng), u(rng), u(rng)};
        const double a = len(rng), b = len(rng);
        const Vec3 mid = root + motion::normalize({u(rng), u(rng), u(rng)}) * a;
        const Vec3 end = mid + motion::normalize({u(rng), u(rng), u(rng)}) * b;
        // A target at a reachable distance, in a random direction.
        const double lo = std::abs(a - b), hi = a + b;
        const double d    = lo + (hi - lo) * frac(rng);
        const Vec3 target = root + motion::normalize({u(rng), u(rng), u(rng)}) * d;
        // Skip chains whose old mid lies (almost) on the root-target line: no plane to keep.
        const Vec3 dir = motion::normalize(target - root);
        const Vec3 off = (mid - root) - dir * motion::dot(mid - root, dir);
        if (motion::norm(off) < 1e-3) continue;
        const TwoBoneSolution s = solve_two_bone_ik(root, mid, end, target, {0, 0, 1});
        ++solved;
        EXPECT_TRUE(s.reached);
        EXPECT_LT(motion::norm(s.end - target), 1e-3);  // the goal: 1 mm
        EXPECT_LT(motion::norm(s.end - target), 1e-9);  // what the closed form gives
        EXPECT_NEAR(motion::norm(s.mid - root), a, 1e-9);
        EXPECT_NEAR(motion::norm(s.end - s.mid), b, 1e-9);
        // The new mid lies in the plane of root, target and the old mid, on the old mid's side.
        const Vec3 n = plane_normal(root, target, mid);
        EXPECT_NEAR(motion::dot(s.mid - root, n), 0.0, 1e-9);
        EXPECT_GT(motion::dot(s.mid - root, off), 0.0);
    }
    EXPECT_GT(solved, 1500);
}

TEST(TwoBoneIK, ATargetOutOfReachStraightensTheChainTowardsIt) {
    const Vec3 root{0, 1, 0}, mid{0, 0.55, 0.05}, end{0, 0.1, 0};
    const Vec3 target{0.3, -0.5, 0.2};
    const TwoBoneSolution s = solve_two_bone_ik(root, mid, end, target, {0, 0, 1});
    const double a = motion::norm(mid - root), b = motion::norm(end - mid);
    EXPECT_FALSE(s.reached);
    EXPECT_NEAR(motion::norm(s.end - root), a + b, 1e-9);
    const Vec3 want = motion::normalize(target - root), got = motion::normalize(s.end - root);
    EXPECT_NEAR(motion::dot(want, got), 1.0, 1e-12);
    EXPECT_NEAR(motion::norm(s.mid - root), a, 1e-9);
}

TEST(TwoBoneIK, AStraightChainBendsTowardsTheHint) {
    const Vec3 root{0, 1, 0}, mid{0, 0.5, 0}, end{0, 0, 0};
    const TwoBoneSolution s = solve_two_bone_ik(root, mid, end, {0, 0.2, 0}, {0, 0, 1});
    EXPECT_TRUE(s.reached);
    EXPECT_NEAR(s.end.y, 0.2, 1e-12);
    EXPECT_GT(s.mid.z, 0.1);  // the knee went forwards, as the hint says
    EXPECT_NEAR(s.mid.x, 0.0, 1e-12);
    EXPECT_NEAR(motion::norm(s.mid - root), 0.5, 1e-12);
}

}  // namespace
}  // namespace phasefusion::rig
