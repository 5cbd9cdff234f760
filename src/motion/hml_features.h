#pragma once

#include "motion/feature_frames.h"
#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::motion {

// HumanML3D's process_file, with the reference's quirks reproduced on purpose (models trained on
// real HumanML3D data expect them; ../shared/golden/README.md section 1.4 lists them, Q1-Q20).
// Computed in double precision; the reference runs float32, so values agree to ~3e-5.
struct HmlFeatureResult {
    FeatureFrames features;  // [T-1, D]
    JointPositions uniform;  // [T, J, 3] after uniform_skeleton (before floor, origin, facing)
    JointPositions global;   // [T, J, 3] after floor, xz origin, facing +Z
    double scale_rt     = 1.0;
    double floor_height = 0.0;
};

// `joints`: [T, J, 3] in the skeleton's units, Y up, T >= 2. `target_offsets` defaults to the
// skeleton's built-in target when empty.
HmlFeatureResult extract_hml_features(const JointPositions& joints, const HmlSkeleton& skeleton,
                                      const std::vector<Vec3>& target_offsets = {});

// Derived target offsets from a reference pose (Skeleton.get_offsets_joints): raw_offset[j] *
// |p[j] - p[parent[j]]|.
std::vector<Vec3> target_offsets_from_pose(const JointPositions& pose, int frame,
                                           const HmlSkeleton& skeleton);

}  // namespace phasefusion::motion
