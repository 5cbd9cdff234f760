#include "motion/skeleton_hierarchy.h"

#include "core/error.h"

namespace phasefusion::motion {

int SkeletonHierarchy::find(std::string_view name) const {
    for (int j = 0; j < n_joints(); ++j)
        if (names[j] == name) return j;
    return -1;
}

void SkeletonHierarchy::validate() const {
    PF_CHECK(names.size() == parents.size() && offsets.size() == parents.size(),
             "{} names, {} parents, {} offsets", names.size(), parents.size(), offsets.size());
    for (int j = 0; j < n_joints(); ++j) {
        if (j == 0) PF_CHECK(parents[0] == -1, "joint 0 must be the root, has parent {}", parents[0]);
        if (j > 0) PF_CHECK(parents[j] >= 0 && parents[j] < j, "joint {} has parent {}", j, parents[j]);
    }
}

LocalMotion make_local_motion(const SkeletonHierarchy& skeleton, const std::vector<Vec3>& root_translation,
                              const std::vector<Quat>& local_rotations) {
    skeleton.validate();
    const int n_frames = static_cast<int>(root_translation.size());
    const int n_joints = skeleton.n_joints();
    PF_CHECK(local_rotations.size() == static_cast<size_t>(n_frames) * n_joints, "{} rotations for [{}, {}]",
             local_rotations.size(), n_frames, n_joints);
    LocalMotion local(n_frames, n_joints);
    local.rotations = local_rotations;
    for (int t = 0; t < n_frames; ++t)
        for (int j = 0; j < n_joints; ++j)
            local.translations[local.index(t, j)] = j == 0 ? root_translation[t] : skeleton.offsets[j];
    return local;
}

FKResult forward_kinematics(const SkeletonHierarchy& skeleton, const LocalMotion& local,
                            bool with_global_rotations) {
    skeleton.validate();
    PF_CHECK(local.n_joints == skeleton.n_joints(), "motion has {} joints, skeleton {}", local.n_joints,
             skeleton.n_joints());
    const size_t n_values = static_cast<size_t>(local.n_frames) * local.n_joints;
    PF_CHECK(local.translations.size() == n_values && local.rotations.size() == n_values,
             "LocalMotion arrays do not match [{}, {}]", local.n_frames, local.n_joints);

    FKResult out;
    out.positions = JointPositions(local.n_frames, local.n_joints);
    std::vector<Quat> global(n_values);
    for (int t = 0; t < local.n_frames; ++t) {
        for (int j = 0; j < local.n_joints; ++j) {
            const size_t i = local.index(t, j);
            const int p    = skeleton.parents[j];
            if (p < 0) {
                global[i] = local.rotations[i];
                out.positions.set(t, j, local.translations[i]);
            } else {
                const Quat& gp = global[local.index(t, p)];
                // Renormalising keeps long chains (100-joint CC rigs) from drifting off unit length.
                global[i] = qnormalize(qmul(gp, local.rotations[i]));
                out.positions.set(t, j, out.positions.at(t, p) + qrot(gp, local.translations[i]));
            }
        }
    }
    if (with_global_rotations) out.global_rotations = std::move(global);
    return out;
}

JointPositions rest_positions(const SkeletonHierarchy& skeleton) {
    LocalMotion local(1, skeleton.n_joints());
    for (int j = 0; j < skeleton.n_joints(); ++j) local.translations[j] = skeleton.offsets[j];
    return forward_kinematics(skeleton, local).positions;
}

}  // namespace phasefusion::motion
