#include "motion/quaternion.h"

#include <gtest/gtest.h>

#include <random>

namespace phasefusion::motion {
namespace {

TEST(Quaternion, QbetweenMapsDirectionsAndHasNonNegativeW) {
    std::mt19937 rng(1);
    std::normal_distribution<double> n;
    for (int i = 0; i < 200; ++i) {
        Vec3 a{n(rng), n(rng), n(rng)}, b{n(rng), n(rng), n(rng)};
        Quat q = qbetween(a, b);
        EXPECT_GE(q.w, 0.0);
        Vec3 r = qrot(q, normalize(a));
        Vec3 e = normalize(b);
        EXPECT_NEAR(r.x, e.x, 1e-12);
        EXPECT_NEAR(r.y, e.y, 1e-12);
        EXPECT_NEAR(r.z, e.z, 1e-12);
    }
}

TEST(Quaternion, MatrixRoundTripAndComposition) {
    std::mt19937 rng(2);
    std::normal_distribution<double> n;
    for (int i = 0; i < 200; ++i) {
        Quat a      = qnormalize({n(rng), n(rng), n(rng), n(rng)});
        Quat b      = qnormalize({n(rng), n(rng), n(rng), n(rng)});
        Quat r      = matrix_to_quat(quat_to_matrix(a));
        double sign = (r.w * a.w + r.x * a.x + r.y * a.y + r.z * a.z) < 0 ? -1 : 1;
        EXPECT_NEAR(r.w * sign, a.w, 1e-12);
        EXPECT_NEAR(r.x * sign, a.x, 1e-12);
        Vec3 v{n(rng), n(rng), n(rng)};
        Vec3 lhs = qrot(qmul(a, b), v), rhs = qrot(a, qrot(b, v));
        EXPECT_NEAR(lhs.x, rhs.x, 1e-12);
        EXPECT_NEAR(lhs.y, rhs.y, 1e-12);
        EXPECT_NEAR(lhs.z, rhs.z, 1e-12);
        Mat3 m = quat_to_matrix(a);
        Vec3 mv{m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
        Vec3 qv = qrot(a, v);
        EXPECT_NEAR(mv.x, qv.x, 1e-12);
        EXPECT_NEAR(mv.z, qv.z, 1e-12);
    }
}

}  // namespace
}  // namespace phasefusion::motion
