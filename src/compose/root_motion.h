#pragma once

#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::compose {

// HumanML3D features hold per-frame increments (root yaw and xz velocity, joint velocities). At
// another fps or tempo an output frame spans `step` model frames, so they are scaled by it and the
// recovered root covers the same metres and degrees per model second as at the model's own rate.
void scale_frame_increments(motion::FeatureFrames& features, double step);

// A loop's root (the first n_cycle frames are one loop; later frames are the next cycle's start,
// kept for measuring the seam): the mean yaw increment over the loop is removed, so the heading
// after a cycle is the heading before it and the xz drift is a constant per cycle. in_place also
// removes all root xz motion and yaw change: the root stays over the origin, facing +Z.
void fix_loop_root(motion::FeatureFrames& features, int n_cycle, bool in_place);

// Continuing existing motion (generate --start-pose): generated joints start at the origin facing
// +Z; this turns them about Y and moves them in xz so that their first frame stands where `source`
// frame `frame` stands and faces where it faces (the hips' and shoulders' facing, motion/facing.h).
// Heights are kept: both sides stand on their own floor.
void continue_from(motion::JointPositions& generated, const motion::JointPositions& source, int frame);

}  // namespace phasefusion::compose
