#pragma once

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

}  // namespace phasefusion::motion
