#include "motion/euler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace phasefusion::motion {
namespace {

Mat3 multiply(const Mat3& a, const Mat3& b) {
    Mat3 m{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) m[r][c] += a[r][k] * b[k][c];
    return m;
}

// Textbook right-handed rotation matrices, independent of the quaternion code.
Mat3 basic_rotation(int axis, double degrees) {
    double c = std::cos(degrees * std::numbers::pi / 180), s = std::sin(degrees * std::numbers::pi / 180);
    if (axis == 0) return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    if (axis == 1) return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

double max_diff(const Mat3& a, const Mat3& b) {
    double d = 0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a[r][c] - b[r][c]));
    return d;
}

TEST(Euler, ParsesAllSixOrdersCaseInsensitively) {
    for (EulerOrder order : kAllEulerOrders) {
        EXPECT_EQ(parse_euler_order(to_string(order)), order);
    }
    EXPECT_EQ(parse_euler_order("zxy"), EulerOrder::ZXY);
    EXPECT_EQ(parse_euler_order("XXY"), std::nullopt);
    EXPECT_EQ(parse_euler_order("XY"), std::nullopt);
    EXPECT_EQ(parse_euler_order("XYW"), std::nullopt);
    EXPECT_EQ(euler_axes(EulerOrder::ZXY), (std::array<int, 3>{2, 0, 1}));
}

TEST(Euler, MatchesMatrixProductsInChannelOrder) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-180, 180);
    for (EulerOrder order : kAllEulerOrders) {
        auto ax = euler_axes(order);
        for (int trial = 0; trial < 50; ++trial) {
            std::array<double, 3> d{angle(rng), angle(rng), angle(rng)};
            Mat3 expected = multiply(multiply(basic_rotation(ax[0], d[0]), basic_rotation(ax[1], d[1])),
                                     basic_rotation(ax[2], d[2]));
            EXPECT_LT(max_diff(euler_to_matrix(order, d), expected), 1e-12) << to_string(order);
        }
    }
}

TEST(Euler, KnownRotations) {
    // Rz(90): X -> Y.
    Vec3 v = qrot(euler_to_quat(EulerOrder::ZXY, {90, 0, 0}), {1, 0, 0});
    EXPECT_NEAR(v.x, 0, 1e-12);
    EXPECT_NEAR(v.y, 1, 1e-12);
    // Rz(90) Rx(90) applied to Y: Rx takes Y to Z, Rz leaves Z: the outer rotation is the first channel.
    v = qrot(euler_to_quat(EulerOrder::ZXY, {90, 90, 0}), {0, 1, 0});
    EXPECT_NEAR(v.z, 1, 1e-12);
    // Rx(90) Rz(90) applied to Y: Rz takes Y to -X, Rx leaves X.
    v = qrot(euler_to_quat(EulerOrder::XZY, {90, 90, 0}), {0, 1, 0});
    EXPECT_NEAR(v.x, -1, 1e-12);
}

TEST(Euler, RoundTripsAtRandomAnglesForAllOrders) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> outer(-179.9, 179.9), middle(-89.9, 89.9);
    for (EulerOrder order : kAllEulerOrders) {
        for (int trial = 0; trial < 200; ++trial) {
            std::array<double, 3> d{outer(rng), middle(rng), outer(rng)};
            std::array<double, 3> back = quat_to_euler(order, euler_to_quat(order, d));
            for (int i = 0; i < 3; ++i)
                EXPECT_NEAR(back[i], d[i], 1e-8) << to_string(order) << " angle " << i;
        }
    }
}

TEST(Euler, RandomQuaternionsComeBackAsTheSameRotation) {
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1);
    for (EulerOrder order : kAllEulerOrders) {
        for (int trial = 0; trial < 200; ++trial) {
            Quat q                  = qnormalize({n(rng), n(rng), n(rng), n(rng)});
            std::array<double, 3> d = quat_to_euler(order, q);
            EXPECT_GT(d[0], -180.0);
            EXPECT_LE(d[0], 180.0);
            EXPECT_GE(d[1], -90.0);
            EXPECT_LE(d[1], 90.0);
            EXPECT_LT(max_diff(euler_to_matrix(order, d), quat_to_matrix(q)), 1e-10) << to_string(order);
        }
    }
}

TEST(Euler, StaysExactAtAndNearGimbalLock) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> outer(-170, 170);
    for (EulerOrder order : kAllEulerOrders) {
        for (double mid : {90.0, -90.0, 90.0 - 1e-7, -90.0 + 1e-7, 89.999, -89.999}) {
            for (int trial = 0; trial < 20; ++trial) {
                std::array<double, 3> d{outer(rng), mid, outer(rng)};
                Mat3 m                     = euler_to_matrix(order, d);
                std::array<double, 3> back = matrix_to_euler(order, m);
                EXPECT_TRUE(std::isfinite(back[0]) && std::isfinite(back[1]) && std::isfinite(back[2]));
                EXPECT_NEAR(back[1], mid, 1e-5) << to_string(order);
                EXPECT_LT(max_diff(euler_to_matrix(order, back), m), 1e-10)
                    << to_string(order) << " mid " << mid;
            }
        }
    }
}

TEST(Euler, GimbalLockPutsTheFreeAngleInTheLastChannel) {
    // XYZ at b = 90: only a + c is defined; a = 0 and c carries it.
    std::array<double, 3> back = quat_to_euler(EulerOrder::XYZ, euler_to_quat(EulerOrder::XYZ, {30, 90, 40}));
    EXPECT_NEAR(back[0], 0, 1e-6);
    EXPECT_NEAR(back[1], 90, 1e-6);
    EXPECT_NEAR(back[2], 70, 1e-6);
}

}  // namespace
}  // namespace phasefusion::motion
