#include "motion/euler.h"

#include <cctype>
#include <numbers>

namespace phasefusion::motion {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Wraps into (-180, 180] so that equal rotations print equal angles.
double wrap_degrees(double d) {
    d = std::remainder(d, 360.0);
    return d <= -180.0 ? d + 360.0 : d;
}

}  // namespace

std::optional<EulerOrder> parse_euler_order(std::string_view axes) {
    if (axes.size() != 3) return std::nullopt;
    std::array<char, 3> up{};
    for (int i = 0; i < 3; ++i) up[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(axes[i])));
    for (EulerOrder order : kAllEulerOrders) {
        std::string_view name = to_string(order);
        if (name[0] == up[0] && name[1] == up[1] && name[2] == up[2]) return order;
    }
    return std::nullopt;
}

std::string_view to_string(EulerOrder order) {
    switch (order) {
        case EulerOrder::XYZ:
            return "XYZ";
        case EulerOrder::XZY:
            return "XZY";
        case EulerOrder::YXZ:
            return "YXZ";
        case EulerOrder::YZX:
            return "YZX";
        case EulerOrder::ZXY:
            return "ZXY";
        case EulerOrder::ZYX:
            return "ZYX";
    }
    return "?";
}

std::array<int, 3> euler_axes(EulerOrder order) {
    std::string_view name = to_string(order);
    return {name[0] - 'X', name[1] - 'X', name[2] - 'X'};
}

Quat axis_rotation(int axis, double degrees) {
    double half = 0.5 * degrees * kDegToRad;
    Quat q{std::cos(half), 0, 0, 0};
    double s = std::sin(half);
    if (axis == 0) q.x = s;
    if (axis == 1) q.y = s;
    if (axis == 2) q.z = s;
    return q;
}

Quat euler_to_quat(EulerOrder order, const std::array<double, 3>& degrees) {
    std::array<int, 3> ax = euler_axes(order);
    return qmul(qmul(axis_rotation(ax[0], degrees[0]), axis_rotation(ax[1], degrees[1])),
                axis_rotation(ax[2], degrees[2]));
}

Mat3 euler_to_matrix(EulerOrder order, const std::array<double, 3>& degrees) {
    return quat_to_matrix(euler_to_quat(order, degrees));
}

std::array<double, 3> matrix_to_euler(EulerOrder order, const Mat3& m) {
    // With R = Ri(a) Rj(b) Rk(c) and s = +1 for an even permutation (i, j, k) of (X, Y, Z), -1 for
    // an odd one: R[i][k] = s sin b, (R[i][i], R[i][j]) = cos b (cos c, -s sin c) and
    // (R[j][k], R[k][k]) = cos b (-s sin a, cos a).
    std::array<int, 3> ax = euler_axes(order);
    const int i = ax[0], j = ax[1], k = ax[2];
    const double s     = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
    const double cos_b = std::hypot(m[i][i], m[i][j]);
    const double b     = std::atan2(s * m[i][k], cos_b);
    // Near gimbal lock the a-terms are cos b times noise; a = 0 there, and c below absorbs the rest.
    const double a = cos_b > 1e-9 ? std::atan2(-s * m[j][k], m[k][k]) : 0.0;
    // c from M = Ri(a)^T R = Rj(b) Rk(c), whose row j is row j of Rk(c): (M[j][i], M[j][j]) =
    // (s sin c, cos c). Taking c from a (not independently) keeps the triple consistent at any b.
    const double ca = std::cos(a), sa = std::sin(a);
    // Row j of Ri(a)^T is (cos a) e_j + (s' sin a) e_k with s' = +1 for (i, j, k) even, -1 odd.
    const double mji = ca * m[j][i] + s * sa * m[k][i];
    const double mjj = ca * m[j][j] + s * sa * m[k][j];
    const double c   = std::atan2(s * mji, mjj);
    return {wrap_degrees(a * kRadToDeg), b * kRadToDeg, wrap_degrees(c * kRadToDeg)};
}

std::array<double, 3> quat_to_euler(EulerOrder order, const Quat& q) {
    return matrix_to_euler(order, quat_to_matrix(q));
}

}  // namespace phasefusion::motion
