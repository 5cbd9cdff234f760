#pragma once

#include <string>
#include <vector>

#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"
#include "motion/quaternion.h"

namespace phasefusion::io {

// A skeleton and its animation as glTF wants them: a rest pose of offsets (no rotations) and, per
// frame, each joint's rotation relative to its parent plus the root's position (metres, Y up).
struct SkeletonAnimation {
    std::vector<std::string> joint_names;  // [J]
    std::vector<int> parents;              // [J], -1 for the root, parents[j] < j
    std::vector<motion::Vec3> rest;        // [J] offset from the parent in the rest pose (rest[0] unused)
    std::vector<motion::Vec3> root;        // [T]
    std::vector<motion::Quat> local;       // [T, J]
    double fps = 20;
    int n_frames() const { return static_cast<int>(root.size()); }
};

// The rigid fit of `joints` (motion::fit_rigid_skeleton, the rotations the BVH holds): its T-pose
// offsets, root path and local rotations.
SkeletonAnimation animation_from_joints(const motion::JointPositions& joints,
                                        const motion::HmlSkeleton& skeleton, double fps);

// glTF 2.0 binary (.glb): one node per joint in the skeleton's hierarchy, one skin over them all
// (inverse bind matrices of the rest pose: importers such as Blender's build an armature from a
// skin), one animation (a rotation channel per joint, normalised quaternions, and the root's
// translation; times in seconds, linear), `extras_json` (a JSON object, the provenance) as
// asset.extras. Internal error for inconsistent sizes.
std::string format_glb(const SkeletonAnimation& animation, const std::string& extras_json,
                       const std::string& generator);

}  // namespace phasefusion::io
