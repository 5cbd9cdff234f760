#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "motion/quaternion.h"

namespace phasefusion::motion {

// Euler angles in BVH's sense. An order names the axes in channel order: "ZXY" means
// R = Rz(a0) * Rx(a1) * Ry(a2) for column vectors, i.e. intrinsic rotations applied in channel order
// (the rotation about the first-listed axis is outermost). Angles are in degrees, right-handed
// (positive = counter-clockwise looking down the axis towards the origin).
enum class EulerOrder { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

inline constexpr std::array<EulerOrder, 6> kAllEulerOrders = {
    EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ, EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

// "ZXY" (case-insensitive) -> EulerOrder; nullopt unless it is a permutation of X, Y, Z.
std::optional<EulerOrder> parse_euler_order(std::string_view axes);
std::string_view to_string(EulerOrder order);
// The three axes in channel order, 0 = X, 1 = Y, 2 = Z.
std::array<int, 3> euler_axes(EulerOrder order);

// Rotation by `degrees` about one coordinate axis (0 = X, 1 = Y, 2 = Z).
Quat axis_rotation(int axis, double degrees);

// degrees[i] is the angle about euler_axes(order)[i].
Quat euler_to_quat(EulerOrder order, const std::array<double, 3>& degrees);
Mat3 euler_to_matrix(EulerOrder order, const std::array<double, 3>& degrees);

// The inverse: angles a0, a2 in (-180, 180] and the middle angle a1 in [-90, 90], such that
// euler_to_quat(order, result) is the same rotation as q (q need not be normalised). At gimbal lock
// (|a1| = 90 degrees, where only a0 +- a2 is defined) a0 is set to 0 and a2 carries the whole
// remaining rotation, so the result still reproduces q to rounding.
std::array<double, 3> quat_to_euler(EulerOrder order, const Quat& q);
std::array<double, 3> matrix_to_euler(EulerOrder order, const Mat3& m);

}  // namespace phasefusion::motion
