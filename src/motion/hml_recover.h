#pragma once

#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::motion {

// HumanML3D's recover_from_ric: integrates root rotation velocity (the half-angle, used as the
// quaternion half-angle) and root linear velocity, then places the ric joints. Rot6d, local
// velocities and contacts are ignored, as in the reference. [T, D] -> [T, J, 3].
JointPositions recover_from_ric(const FeatureFrames& features, int n_joints);

}  // namespace phasefusion::motion
