#include "rig/motion_cleanup.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "motion/hml_skeleton.h"
#include "motion/rigid_fit.h"

namespace phasefusion::rig {
namespace {
using motion::JointPositions;
using motion::Quat;
using motion::Vec3;

// A rigid loop's fit, frames [0, T] (frame T the next cycle's first), with the seam eased shut over
// the cycle: local rotations and the root's height (and in place its xz) move by t/T of the step
// from frame T back to frame 0.
void close_seam(motion::RigidFit& fit, bool in_place) {
    const auto& sk = motion::t2m_skeleton();
    const int T = fit.n_frames - 1, J = fit.n_joints;
    std::vector<Quat> local = motion::local_rotations(fit, sk);
    auto L                  = [&](int t, int j) -> Quat& { return local[static_cast<size_t>(t) * J + j]; };
    std::vector<Quat> delta(J);
    for (int j = 0; j < J; ++j) delta[j] = motion::qmul(L(0, j), motion::qconj(L(T, j)));
    Vec3 root_step = fit.root[0] - fit.root[T];
    if (!in_place) root_step.x = root_step.z = 0;  // the travel per cycle is the loop's, not a seam
    for (int t = 1; t <= T; ++t) {
        const double w = static_cast<double>(t) / T;
        for (int j = 0; j < J; ++j)
            L(t, j) = motion::qnormalize(motion::qmul(motion::qslerp_identity(delta[j], w), L(t, j)));
        fit.root[t] += root_step * w;
    }
    motion::set_local_rotations(fit, local, sk);
}

// The same seam closed on positions (the reference the feet follow): each joint moves by t/T of
// the step from frame T back to frame 0, the root's travel per cycle aside unless in place.
JointPositions close_seam_positions(const JointPositions& raw, bool in_place) {
    const int T = raw.n_frames - 1, J = raw.n_joints;
    Vec3 travel = raw.at(T, 0) - raw.at(0, 0);
    travel.y    = 0;
    if (in_place) travel = {};
    JointPositions out = raw;
    for (int j = 0; j < J; ++j) {
        const Vec3 step = raw.at(0, j) - (raw.at(T, j) - travel);
        for (int t = 1; t <= T; ++t) out.set(t, j, raw.at(t, j) + step * (static_cast<double>(t) / T));
    }
    return out;
}

// The rigid fit of `raw` with each joint's local rotation and the root's path smoothed over time
// (`passes` of a [1, 2, 1] / 4 filter, the first and last frames kept): the recovered joints carry
// per-frame noise of their own, which a rigid chain adds up towards the hands (a walk's wrist jerk
// 0.019 recovered, 0.025 fitted) and which legs reaching for pinned feet turn into a trembling knee.
motion::RigidFit fit_on(const JointPositions& joints, const std::vector<Vec3>& rest) {
    const auto& sk = motion::t2m_skeleton();
    return rest.empty() ? motion::fit_rigid_skeleton(joints, sk)
                        : motion::fit_rigid_skeleton(joints, sk, rest);
}

motion::RigidFit smooth_rigid(const JointPositions& raw, int passes, const std::vector<Vec3>& rest) {
    const auto& sk       = motion::t2m_skeleton();
    motion::RigidFit fit = fit_on(raw, rest);
    const int T = fit.n_frames, J = fit.n_joints;
    if (passes <= 0 || T < 3) return fit;
    std::vector<Quat> local = motion::local_rotations(fit, sk);
    // One hemisphere per joint along time, so that neighbours average the short way.
    for (int j = 0; j < J; ++j)
        for (int t = 1; t < T; ++t) {
            const Quat& a = local[static_cast<size_t>(t - 1) * J + j];
            Quat& b       = local[static_cast<size_t>(t) * J + j];
            if (a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0) b = {-b.w, -b.x, -b.y, -b.z};
        }
    for (int pass = 0; pass < passes; ++pass) {
        const std::vector<Quat> q = local;
        const std::vector<Vec3> r = fit.root;
        for (int t = 1; t + 1 < T; ++t) {
            for (int j = 0; j < J; ++j) {
                const Quat& a = q[static_cast<size_t>(t - 1) * J + j];
                const Quat& b = q[static_cast<size_t>(t) * J + j];
                const Quat& c = q[static_cast<size_t>(t + 1) * J + j];
                local[static_cast<size_t>(t) * J + j] =
                    motion::qnormalize({(a.w + 2 * b.w + c.w) / 4, (a.x + 2 * b.x + c.x) / 4,
                                        (a.y + 2 * b.y + c.y) / 4, (a.z + 2 * b.z + c.z) / 4});
            }
            fit.root[t] = (r[t - 1] + r[t] * 2 + r[t + 1]) * 0.25;
        }
    }
    motion::set_local_rotations(fit, local, sk);
    return fit;
}

}  // namespace

CleanedMotion clean_motion(const JointPositions& raw, const motion::FeatureFrames& features, double fps,
                           const CleanupOptions& o) {
    PF_CHECK(raw.n_frames == features.n_frames, "{} frames of joints, {} of features", raw.n_frames,
             features.n_frames);
    const auto& sk = motion::t2m_skeleton();
    CleanedMotion out;
    out.contacts = clean_contacts(features, fps, o.contacts);
    if (raw.n_frames == 0) return out;
    const JointPositions rigid =
        motion::forward_kinematics(smooth_rigid(raw, o.smoothing_passes, o.rest), sk);
    const LockedFeet locked = lock_feet(rigid, out.contacts, fps, o.locking, &raw);
    if (!motion::has_rigid_fit(locked.joints, sk)) {
        // Degenerate legs (an untrained model's folded bones): the rigid motion, nothing pinned.
        out.joints = rigid;
        std::fill(out.contacts.on.begin(), out.contacts.on.end(), uint8_t(0));
        return out;
    }
    // The locked joints are rigid already; the fit turns them into the rotations the BVH holds and
    // its forward kinematics is what every other output writes.
    out.joints   = motion::forward_kinematics(fit_on(locked.joints, o.rest), sk);
    out.contacts = locked.contacts;
    return out;
}

CleanedMotion clean_loop(const JointPositions& raw, const motion::FeatureFrames& features, double fps,
                         bool in_place, const CleanupOptions& o) {
    PF_CHECK(raw.n_frames == features.n_frames && raw.n_frames >= 3, "a loop of {} frames and {} of features",
             raw.n_frames, features.n_frames);
    const auto& sk = motion::t2m_skeleton();
    const int T = raw.n_frames - 1, J = raw.n_joints;
    motion::RigidFit fit = smooth_rigid(raw, o.smoothing_passes, o.rest);
    close_seam(fit, in_place);
    const JointPositions closed     = motion::forward_kinematics(fit, sk);
    const JointPositions closed_raw = close_seam_positions(raw, in_place);
    const Vec3 travel               = closed.at(T, 0) - closed.at(0, 0);  // per cycle, xz only
    const Vec3 drift{travel.x, 0, travel.z};

    // Enough cycles on either side that the floor's smoothing and the easing never see the ends.
    const double reach_s = 4 * o.locking.floor_sigma_s + 2 * (o.locking.blend_s + o.locking.swing_s);
    const int side       = std::max(1, static_cast<int>(std::ceil(reach_s * fps / T)));
    const int copies     = 2 * side + 1;
    JointPositions tiled(copies * T, J), tiled_raw(copies * T, J);
    motion::FeatureFrames tiled_features(copies * T, features.dim);
    for (int k = 0; k < copies; ++k)
        for (int t = 0; t < T; ++t) {
            for (int j = 0; j < J; ++j) {
                tiled.set(k * T + t, j, closed.at(t, j) + drift * (k - side));
                tiled_raw.set(k * T + t, j, closed_raw.at(t, j) + drift * (k - side));
            }
            std::copy(features.row(t), features.row(t) + features.dim, tiled_features.row(k * T + t));
        }
    // Contacts cleaned on the repeated cycle, so that one across the seam is one contact.
    const FootContacts tiled_contacts = clean_contacts(tiled_features, fps, o.contacts);
    FootLocking locking               = o.locking;
    if (in_place) locking.lock_horizontal = false;
    const LockedFeet locked = lock_feet(tiled, tiled_contacts, fps, locking, &tiled_raw);

    JointPositions with_next = motion::joint_frames(locked.joints, side * T, side * T + T + 1);
    const bool pinned        = motion::has_rigid_fit(with_next, sk);
    // Degenerate legs (an untrained model's folded bones): the closed rigid loop, nothing pinned.
    with_next = pinned ? motion::forward_kinematics(fit_on(with_next, o.rest), sk) : closed;
    CleanedMotion out;
    out.joints    = motion::joint_frames(with_next, 0, T);
    out.loop_next = motion::joint_frames(with_next, T, T + 1);
    FootContacts cycle;
    cycle.n_frames = T;
    cycle.on.assign(locked.contacts.on.begin() + static_cast<long>(side) * T * kContactChannels,
                    locked.contacts.on.begin() + static_cast<long>(side + 1) * T * kContactChannels);
    if (!pinned) std::fill(cycle.on.begin(), cycle.on.end(), uint8_t(0));
    out.contacts = std::move(cycle);
    return out;
}

}  // namespace phasefusion::rig
