#include "rig/keyframe_warp.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "motion/facing.h"
#include "motion/hml_skeleton.h"
#include "motion/rigid_fit.h"
#include "rig/floor_path.h"
#include "rig/foot_contacts.h"

namespace phasefusion::rig {
namespace {
using motion::JointPositions;
using motion::Quat;
using motion::Vec3;

double bump(double x) {
    const double a = 1 - x * x;
    return std::abs(x) >= 1 ? 0.0 : a * a * a;
}

// Each key's window in frames, at most `window_s` and never reaching another key's frame.
std::vector<double> windows_of(const std::vector<KeyPose>& keys, double fps, const KeyframeWarp& o) {
    std::vector<double> w(keys.size(), std::max(1.0, o.window_s * fps));
    for (size_t i = 0; i < keys.size(); ++i)
        for (size_t k = 0; k < keys.size(); ++k)
            if (k != i) w[i] = std::min(w[i], static_cast<double>(std::abs(keys[i].frame - keys[k].frame)));
    return w;
}

// Frame `t` of a fit whose local rotations are now `local` [T, J], as a one-frame fit: what a key
// is placed on, without posing the whole take again for every key.
motion::RigidFit frame_of(const motion::RigidFit& fit, const std::vector<Quat>& local, int t) {
    const int J = fit.n_joints;
    motion::RigidFit one;
    one.n_frames = 1;
    one.n_joints = J;
    one.rest     = fit.rest;
    one.root     = {fit.root[static_cast<size_t>(t)]};
    one.global.resize(static_cast<size_t>(J));
    const std::vector<Quat> at(local.begin() + static_cast<long>(t) * J,
                               local.begin() + static_cast<long>(t + 1) * J);
    motion::set_local_rotations(one, at, motion::t2m_skeleton());
    return one;
}

}  // namespace

JointPositions place_key_pose(const JointPositions& key, const JointPositions& motion, int frame) {
    const double key_facing = motion::facing_angles(key.xyz, 1, key.n_joints)[0];
    const JointPositions at = motion::joint_frames(motion, frame, frame + 1);
    const double theta      = motion::facing_angles(at.xyz, 1, at.n_joints)[0] - key_facing;
    const Vec3 from = key.at(0, 0), to = motion.at(frame, 0);
    JointPositions out(1, key.n_joints);
    for (int j = 0; j < key.n_joints; ++j) {
        const Vec3 p       = key.at(0, j);
        const FloorPoint d = turn({p.x - from.x, p.z - from.z}, theta);
        out.set(0, j, {to.x + d.x, p.y, to.z + d.z});
    }
    return out;
}

void check_key_poses(const std::vector<KeyPose>& keys, int n_frames) {
    const int J = motion::t2m_skeleton().n_joints();
    for (size_t i = 0; i < keys.size(); ++i) {
        const std::string field = fmt::format("keyframes[{}]", i);
        PF_EXPECT_INPUT(keys[i].frame >= 0 && keys[i].frame < n_frames, (Where{"", 0, field + ".frame"}),
                        "frame {} is outside the take's frames [0, {}]", keys[i].frame, n_frames - 1);
        PF_EXPECT_INPUT(keys[i].pose.n_frames == 1 && keys[i].pose.n_joints == J, (Where{"", 0, field}),
                        "a pose is [1, {}, 3] joints, got [{}, {}, 3]", J, keys[i].pose.n_frames,
                        keys[i].pose.n_joints);
        for (double v : keys[i].pose.xyz)
            PF_EXPECT_INPUT(std::isfinite(v), (Where{"", 0, field}), "holds a value that is not finite");
        for (size_t k = 0; k < i; ++k)
            PF_EXPECT_INPUT(keys[k].frame != keys[i].frame, (Where{"", 0, field + ".frame"}),
                            "keyframes[{}] is at frame {} already", k, keys[i].frame);
    }
}

void release_moved_contacts(const JointPositions& before, const JointPositions& after,
                            std::vector<uint8_t>& contacts, double fps, double max_speed) {
    const int T = before.n_frames;
    PF_CHECK(after.n_frames == T && contacts.size() == static_cast<size_t>(T) * kContactChannels,
             "{} and {} frames, {} contacts", T, after.n_frames, contacts.size());
    for (int c = 0; c < kContactChannels; ++c) {
        const int j = kContactJoints[c];
        for (int t = 1; t < T; ++t) {
            const Vec3 d = (after.at(t, j) - before.at(t, j)) - (after.at(t - 1, j) - before.at(t - 1, j));
            if (std::hypot(d.x, d.z) * fps <= max_speed) continue;
            contacts[static_cast<size_t>(t) * kContactChannels + c]     = 0;
            contacts[static_cast<size_t>(t - 1) * kContactChannels + c] = 0;
        }
    }
}

std::vector<Vec3> rest_of_key_pose(const KeyPose& key) {
    return motion::fit_rigid_skeleton(key.pose, motion::t2m_skeleton()).rest;
}

JointPositions meet_key_poses_rigid(const JointPositions& joints, const std::vector<KeyPose>& keys,
                                    double fps, const std::vector<Vec3>& rest, const KeyframeWarp& o) {
    check_key_poses(keys, joints.n_frames);
    const auto& sk = motion::t2m_skeleton();
    const int T = joints.n_frames, J = joints.n_joints;
    motion::RigidFit fit             = motion::fit_rigid_skeleton(joints, sk, rest);
    std::vector<Quat> local          = motion::local_rotations(fit, sk);
    const std::vector<double> window = windows_of(keys, fps, o);
    for (size_t i = 0; i < keys.size(); ++i) {
        const int F = keys[i].frame;
        // Placed on the motion as it is now (after the keys before it, whose windows end short of F).
        const JointPositions now          = motion::forward_kinematics(frame_of(fit, local, F), sk);
        const JointPositions placed       = place_key_pose(keys[i].pose, now, 0);
        const motion::RigidFit key        = motion::fit_rigid_skeleton(placed, sk, rest);
        const std::vector<Quat> key_local = motion::local_rotations(key, sk);
        std::vector<Quat> delta(J);
        for (int j = 0; j < J; ++j)
            delta[j] = motion::qmul(key_local[j], motion::qconj(local[static_cast<size_t>(F) * J + j]));
        const Vec3 root_delta = key.root[0] - fit.root[F];
        const int lo          = std::max(0, static_cast<int>(std::ceil(F - window[i]))),
                  hi          = std::min(T - 1, static_cast<int>(std::floor(F + window[i])));
        for (int t = lo; t <= hi; ++t) {
            const double w = t == F ? 1.0 : bump((t - F) / window[i]);
            if (w == 0) continue;
            for (int j = 0; j < J; ++j) {
                Quat& q = local[static_cast<size_t>(t) * J + j];
                q       = t == F ? key_local[j]
                                 : motion::qnormalize(motion::qmul(motion::qslerp_identity(delta[j], w), q));
            }
            fit.root[t] += root_delta * w;
        }
    }
    motion::set_local_rotations(fit, local, sk);
    return motion::forward_kinematics(fit, sk);
}

JointPositions meet_key_poses(const JointPositions& joints, const std::vector<KeyPose>& keys, double fps,
                              const KeyframeWarp& o) {
    check_key_poses(keys, joints.n_frames);
    const int T = joints.n_frames, J = joints.n_joints;
    JointPositions out               = joints;
    const std::vector<double> window = windows_of(keys, fps, o);
    for (size_t i = 0; i < keys.size(); ++i) {
        const int F                 = keys[i].frame;
        const JointPositions placed = place_key_pose(keys[i].pose, out, F);
        std::vector<Vec3> delta(J);
        for (int j = 0; j < J; ++j) delta[j] = placed.at(0, j) - out.at(F, j);
        const int lo = std::max(0, static_cast<int>(std::ceil(F - window[i]))),
                  hi = std::min(T - 1, static_cast<int>(std::floor(F + window[i])));
        for (int t = lo; t <= hi; ++t) {
            const double w = t == F ? 1.0 : bump((t - F) / window[i]);
            for (int j = 0; j < J; ++j) out.set(t, j, out.at(t, j) + delta[j] * w);
        }
    }
    return out;
}

}  // namespace phasefusion::rig
