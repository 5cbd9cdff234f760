#pragma once

#include <vector>

#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::motion {

// One rigid skeleton posed to follow joint positions: constant bone offsets, a global rotation per
// joint and frame, the root's path. Its forward kinematics is what every joint output of
// `generate` holds and what the BVH stores, so bone lengths are constant and the formats agree.
struct RigidFit {
    int n_frames = 0, n_joints = 0;
    std::vector<Vec3> rest;    // [J] offset from the parent in the rest pose, metres (rest[0] unused)
    std::vector<Vec3> root;    // [T] the root joint's position
    std::vector<Quat> global;  // [T, J] each joint's rotation from the rest pose, in world axes

    const Quat& rotation(int t, int j) const { return global[static_cast<size_t>(t) * n_joints + j]; }
    Quat& rotation(int t, int j) { return global[static_cast<size_t>(t) * n_joints + j]; }
};

// The least-distorted rigid fit of positions (the IK joints_to_bvh has always done):
//  - a joint with one child turns its bone onto the child's direction by the smallest rotation
//    relative to its parent (no added twist);
//  - a joint with several children (pelvis, spine3) gets the rotation of the frame spanned by its
//    upward child and the left-right pair of the others;
//  - rest offsets are the T-pose (raw offsets times the mean bone length), except those of the
//    children of multi-child joints, which are taken from frame 0 so a rigid body is reproduced
//    exactly.
// Positions of a rigid skeleton (forward_kinematics of a fit, every imported clip) are reproduced to
// rounding. Throws BadInput for a zero-length or non-finite bone.
RigidFit fit_rigid_skeleton(const JointPositions& joints, const HmlSkeleton& skeleton);
// The same rotations for a skeleton whose bones are given ([J] offsets as RigidFit::rest): the
// positions are reproduced where `joints` has those bones (a key pose on the take's skeleton).
RigidFit fit_rigid_skeleton(const JointPositions& joints, const HmlSkeleton& skeleton,
                            const std::vector<Vec3>& rest);

// Each joint's rotation relative to its parent's (the root's: its global one), [T, J]: what a BVH
// stores, and what smoothing and seam closing work on.
std::vector<Quat> local_rotations(const RigidFit& fit, const HmlSkeleton& skeleton);
// The inverse: each joint's global rotation from `local` [T, J], parents first, normalised.
void set_local_rotations(RigidFit& fit, const std::vector<Quat>& local, const HmlSkeleton& skeleton);

// Whether fit_rigid_skeleton can take `joints`: every bone of every frame of finite, non-zero length
// (an untrained model's output can fold a bone to a point).
bool has_rigid_fit(const JointPositions& joints, const HmlSkeleton& skeleton);

// The joints of a fit: root, then each joint at its parent plus the parent's rotation of its rest
// offset. [T, J, 3]
JointPositions forward_kinematics(const RigidFit& fit, const HmlSkeleton& skeleton);

// fit_rigid_skeleton then forward_kinematics: the rigid motion nearest `joints`.
JointPositions rigid_joints(const JointPositions& joints, const HmlSkeleton& skeleton);

}  // namespace phasefusion::motion
