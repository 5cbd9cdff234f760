#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "motion/quaternion.h"

namespace phasefusion::motion {

// Global joint positions of a clip: [n_frames, n_joints, 3], row-major, double precision. Units and
// axes are the producer's to state (HumanML3D: metres, Y up).
struct JointPositions {
    int n_frames = 0;
    int n_joints = 0;
    std::vector<double> xyz;  // [n_frames, n_joints, 3]

    JointPositions() = default;
    JointPositions(int frames, int joints)
        : n_frames(frames), n_joints(joints), xyz(static_cast<size_t>(frames) * joints * 3, 0.0) {}

    Vec3 at(int t, int j) const {
        const double* p = &xyz[(static_cast<size_t>(t) * n_joints + j) * 3];
        return {p[0], p[1], p[2]};
    }
    void set(int t, int j, const Vec3& v) {
        double* p = &xyz[(static_cast<size_t>(t) * n_joints + j) * 3];
        p[0] = v.x, p[1] = v.y, p[2] = v.z;
    }
};

// Frames [from, to) of `joints` (0 <= from <= to <= n_frames, not checked).
inline JointPositions joint_frames(const JointPositions& joints, int from, int to) {
    JointPositions out(to - from, joints.n_joints);
    const size_t per = static_cast<size_t>(joints.n_joints) * 3;
    std::copy(joints.xyz.begin() + static_cast<long>(from * per),
              joints.xyz.begin() + static_cast<long>(to * per), out.xyz.begin());
    return out;
}

// `a`'s frames, then `b`'s (the same joint count, not checked): e.g. a loop and the first frame of
// its next cycle.
inline JointPositions concat_frames(const JointPositions& a, const JointPositions& b) {
    JointPositions out(a.n_frames + b.n_frames, a.n_joints);
    std::copy(a.xyz.begin(), a.xyz.end(), out.xyz.begin());
    std::copy(b.xyz.begin(), b.xyz.end(), out.xyz.begin() + static_cast<long>(a.xyz.size()));
    return out;
}

}  // namespace phasefusion::motion
