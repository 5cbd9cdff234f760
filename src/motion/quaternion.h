#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace phasefusion::motion {

// Plain double-precision 3-vectors and unit quaternions (w, x, y, z), Hamilton product, acting on
// column vectors: qrot(q, v) = q v q*. These follow HumanML3D's common/quaternion.py conventions.
struct Vec3 {
    double x = 0, y = 0, z = 0;

    Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
    Vec3 operator-() const { return {-x, -y, -z}; }
    Vec3& operator+=(const Vec3& o) { return *this = *this + o; }
};

inline double dot(const Vec3& a, const Vec3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) {
    return std::sqrt(dot(a, a));
}
inline Vec3 normalize(const Vec3& a) {
    return a * (1.0 / norm(a));
}

struct Quat {
    double w = 1, x = 0, y = 0, z = 0;
};

inline Quat qmul(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Quat qconj(const Quat& q) {
    return {q.w, -q.x, -q.y, -q.z};
}
inline Quat qnormalize(const Quat& q) {
    double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// v + 2 (w (u x v) + u x (u x v)), u = (x, y, z): exact for unit q.
inline Vec3 qrot(const Quat& q, const Vec3& v) {
    Vec3 u{q.x, q.y, q.z};
    Vec3 uv  = cross(u, v);
    Vec3 uuv = cross(u, uv);
    return v + (uv * q.w + uuv) * 2.0;
}

// The minimal-arc rotation taking direction a onto direction b, as HumanML3D's qbetween:
// normalize([|a||b| + a.b, a x b]). w >= 0 always; NaN when a = -b exactly.
inline Quat qbetween(const Vec3& a, const Vec3& b) {
    Vec3 v   = cross(a, b);
    double w = std::sqrt(dot(a, a) * dot(b, b)) + dot(a, b);
    return qnormalize({w, v.x, v.y, v.z});
}

inline Quat qaxis_angle(const Vec3& unit_axis, double radians) {
    double s = std::sin(radians / 2);
    return {std::cos(radians / 2), unit_axis.x * s, unit_axis.y * s, unit_axis.z * s};
}

// The rotation a fraction `w` of the way from the identity to `q`, the short way round: a weight
// on a rotation (seam closing, key poses spread over a window).
inline Quat qslerp_identity(const Quat& q, double w) {
    const Quat r   = q.w < 0 ? Quat{-q.w, -q.x, -q.y, -q.z} : q;
    const double s = std::sqrt(std::max(0.0, 1 - r.w * r.w));
    if (s < 1e-12) return {};
    return qaxis_angle({r.x / s, r.y / s, r.z / s}, 2 * std::acos(std::clamp(r.w, -1.0, 1.0)) * w);
}

// Row-major 3x3 rotation matrix m[row][col], with HumanML3D's 2/|q|^2 scaling.
using Mat3 = std::array<std::array<double, 3>, 3>;

inline Mat3 quat_to_matrix(const Quat& q) {
    double s = 2.0 / (q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    double w = q.w, x = q.x, y = q.y, z = q.z;
    return {{{1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)},
             {s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)},
             {s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)}}};
}

// Inverse of quat_to_matrix for a proper rotation matrix (Shepperd's method, w >= 0).
Quat matrix_to_quat(const Mat3& m);

}  // namespace phasefusion::motion
