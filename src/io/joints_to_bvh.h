#pragma once

#include "io/bvh_reader.h"
#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::io {

struct JointsToBVHOptions {
    double fps             = 20.0;
    double units_per_metre = 100.0;  // BVH in centimetres, what Blender, Unity and Unreal expect
};

// Turns HumanML3D joint positions (metres, Y up, e.g. recovered from features) into a BVH on the
// skeleton's own hierarchy: the rotations of motion::fit_rigid_skeleton (motion/rigid_fit.h) as ZYX
// Euler angles, its rest offsets as the OFFSETs. Leaves carry an End Site along their raw offset.
// For motion that came from a rigid skeleton (every imported clip, every cleaned generation),
// reading the BVH back gives the input joints to rounding; for raw generated motion it is the
// least-distorted rigid fit.
BVHFile joints_to_bvh(const motion::JointPositions& joints, const motion::HmlSkeleton& skeleton,
                      const JointsToBVHOptions& options = {});

}  // namespace phasefusion::io
