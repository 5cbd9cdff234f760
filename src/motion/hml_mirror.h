#pragma once

#include <vector>

#include "motion/feature_frames.h"
#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::motion {

// Left/right mirroring (HumanML3D's "M" clips): x -> -x with every left joint swapped for its
// right twin. Doubles a training set without new capture; a caption's "left" and "right" must be
// swapped with it (data/label_captions does that for the texts it writes).

// mirror[j] = the joint j trades places with (j itself on the spine). The twins are the two leg
// chains and the two arm chains of the skeleton's kinematic_chain (0 <-> 1, 3 <-> 4).
std::vector<int> mirror_joint_map(const HmlSkeleton& skeleton);

JointPositions mirror_joints(const JointPositions& joints, const HmlSkeleton& skeleton);

// The same mirror applied to HumanML3D features directly, so that no joints need recomputing:
// yaw velocity and every x component negate, joints trade slots, local rotations R become
// M R M (M = diag(-1, 1, 1)), and the left and right foot contacts swap.
FeatureFrames mirror_hml_features(const FeatureFrames& features, const HmlSkeleton& skeleton);

}  // namespace phasefusion::motion
