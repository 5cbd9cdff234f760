#pragma once

#include <cmath>

#include "motion/hml_skeleton.h"
#include "motion/rigid_fit.h"

namespace phasefusion::rig::testing {

// A rigid SMPL-22 figure (the t2m target skeleton) with bent knees, its pelvis gliding along +Z at
// `speed` metres per frame, `n` frames; the lowest toe on y = toe_height at frame 0.
inline motion::RigidFit gliding_figure(int n, double speed, double toe_height) {
    const auto& sk = motion::t2m_skeleton();
    motion::RigidFit fit;
    fit.n_frames = n;
    fit.n_joints = sk.n_joints();
    fit.rest     = sk.target_offsets;
    fit.root.assign(n, motion::Vec3{});
    fit.global.assign(static_cast<size_t>(n) * fit.n_joints, motion::Quat{});
    const motion::Vec3 x{1, 0, 0};
    for (int t = 0; t < n; ++t) {
        for (int hip : {1, 2}) fit.rotation(t, hip) = motion::qaxis_angle(x, -0.35);  // thigh forwards
        for (int knee : {4, 5}) fit.rotation(t, knee) = motion::qaxis_angle(x, 0.3);  // shin back
        for (int ankle : {7, 8}) fit.rotation(t, ankle) = motion::qaxis_angle(x, 0.3);
        for (int toe : {10, 11}) fit.rotation(t, toe) = fit.rotation(t, 7);
        fit.root[t] = {0, 0, speed * t};
    }
    const motion::JointPositions p = motion::forward_kinematics(fit, sk);
    const double lift              = toe_height - std::min(p.at(0, 10).y, p.at(0, 11).y);
    for (auto& r : fit.root) r.y += lift;
    return fit;
}

inline double bone_length(const motion::JointPositions& p, int t, int j) {
    return motion::norm(p.at(t, j) - p.at(t, motion::t2m_skeleton().parents[j]));
}

}  // namespace phasefusion::rig::testing
