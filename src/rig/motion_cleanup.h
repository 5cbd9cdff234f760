#pragma once

#include <vector>

#include "motion/feature_frames.h"
#include "motion/joint_positions.h"
#include "rig/foot_contacts.h"
#include "rig/foot_locking.h"

namespace phasefusion::rig {

// The clean-up stage of generation (docs/cleanup.md): the model's raw joints onto one rigid
// skeleton, their foot contacts cleaned, the feet pinned while they touch. Every joint output of
// `generate` is the result's joints, which are the forward kinematics of the rotations the BVH
// holds (motion/rigid_fit.h).
struct CleanupOptions {
    ContactCleaning contacts;
    FootLocking locking;
    // Passes of a [1, 2, 1] / 4 filter over the rigid fit's local rotations and root path before
    // the feet are pinned (docs/cleanup.md: the recovered joints' per-frame noise, which the rigid
    // chain adds up and the leg IK amplifies; FlowMDM's jerk at joins measured with 0, 1, 2).
    int smoothing_passes = 2;
    // The skeleton's bones (motion::RigidFit::rest); empty: the motion's own mean bone lengths. A
    // take with key poses gets the first key's, so that the key is met exactly (rig/keyframe_warp.h).
    std::vector<motion::Vec3> rest;
};

struct CleanedMotion {
    motion::JointPositions joints;     // [T, 22, 3], constant bone lengths
    FootContacts contacts;             // [T, 4] as locked
    motion::JointPositions loop_next;  // a loop's first frame of the next cycle [1, 22, 3]; else empty
};

// `raw` [T, 22, 3] recovered from `features` [T, 263] at `fps`.
CleanedMotion clean_motion(const motion::JointPositions& raw, const motion::FeatureFrames& features,
                           double fps, const CleanupOptions& options = {});

// A loop: `raw` and `features` have one frame more than the loop, the first frame of the next
// cycle. The seam is closed first (each joint's local rotation and the root's height, and in place
// its xz, eased over the cycle so that the frame after the last is the first again), then the feet
// are pinned on the cycle repeated, so that contacts across the seam stay one contact and the
// result repeats exactly. In place, pins hold heights only.
CleanedMotion clean_loop(const motion::JointPositions& raw, const motion::FeatureFrames& features, double fps,
                         bool in_place, const CleanupOptions& options = {});

}  // namespace phasefusion::rig
