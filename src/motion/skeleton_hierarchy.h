#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motion/joint_positions.h"
#include "motion/quaternion.h"

namespace phasefusion::motion {

// A generic joint tree (any rig, any units): what a BVH HIERARCHY section describes. Joints are
// stored parents first (parents[j] < j, -1 for the root), so a single forward pass does FK.
// Offsets are each joint's rest position in its parent's frame, in the source's units.
struct SkeletonHierarchy {
    std::vector<std::string> names;
    std::vector<int> parents;
    std::vector<Vec3> offsets;

    int n_joints() const { return static_cast<int>(parents.size()); }
    // Index of the joint called `name`, -1 if there is none.
    int find(std::string_view name) const;
    // Throws Internal (a programming error, not user input) unless the arrays agree in length,
    // parents[0] == -1 and 0 <= parents[j] < j for every other joint.
    void validate() const;
};

// Per-frame local transforms: joint j's origin in its parent's frame (the root's in world) and its
// local rotation, so that G_j = G_parent * R_j and P_j = P_parent + G_parent * t_j.
struct LocalMotion {
    int n_frames = 0;
    int n_joints = 0;
    std::vector<Vec3> translations;  // [n_frames, n_joints]
    std::vector<Quat> rotations;     // [n_frames, n_joints], unit quaternions

    LocalMotion() = default;
    LocalMotion(int frames, int joints)
        : n_frames(frames),
          n_joints(joints),
          translations(static_cast<size_t>(frames) * joints),
          rotations(static_cast<size_t>(frames) * joints) {}

    size_t index(int t, int j) const { return static_cast<size_t>(t) * n_joints + j; }
};

// Builds LocalMotion from the usual split: translations are the rest offsets except the root's,
// which is root_translation[t] (absolute, in world, not added to the root offset).
LocalMotion make_local_motion(const SkeletonHierarchy& skeleton, const std::vector<Vec3>& root_translation,
                              const std::vector<Quat>& local_rotations);  // [T], [T, J]

struct FKResult {
    JointPositions positions;            // [n_frames, n_joints, 3], world, the source's units and axes
    std::vector<Quat> global_rotations;  // [n_frames, n_joints] when asked for, else empty
};

FKResult forward_kinematics(const SkeletonHierarchy& skeleton, const LocalMotion& local,
                            bool with_global_rotations = false);

// The rest pose (identity rotations, root at its offset) as one frame.
JointPositions rest_positions(const SkeletonHierarchy& skeleton);

}  // namespace phasefusion::motion
