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
// skeleton's own hierarchy, with per-joint rotations found by position IK:
//  - a joint with one child turns its bone onto the child's direction by the smallest rotation
//    relative to its parent (no added twist);
//  - a joint with several children (pelvis, spine3) gets the rotation of the frame spanned by its
//    upward child and the left-right pair of the others;
//  - rest offsets are the T-pose (raw offsets times the mean bone length), except those of the
//    children of multi-child joints, which are taken from frame 0 so a rigid body is reproduced
//    exactly. Leaves carry an End Site along their raw offset.
// For motion that came from a rigid skeleton (every imported clip), reading the BVH back gives the
// input joints to rounding; for generated motion it is the least-distorted rigid fit.
BVHFile joints_to_bvh(const motion::JointPositions& joints, const motion::HmlSkeleton& skeleton,
                      const JointsToBVHOptions& options = {});

}  // namespace phasefusion::io
