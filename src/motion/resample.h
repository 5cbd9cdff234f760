#pragma once

#include "motion/joint_positions.h"

namespace phasefusion::motion {

// Resamples a clip from source_fps to target_fps by linear interpolation between neighbouring
// frames. Output frame k is the pose at time k / target_fps (frame 0 at time 0); the clip keeps its
// duration, so there are floor((T - 1) * target_fps / source_fps) + 1 output frames (T = 0 gives 0,
// T = 1 gives 1). Units and axes are unchanged. Throws BadInput (field "fps") unless both rates are
// finite and positive.
JointPositions resample_linear(const JointPositions& positions, double source_fps, double target_fps);

// The number of frames resample_linear returns.
int resampled_frame_count(int n_frames, double source_fps, double target_fps);

}  // namespace phasefusion::motion
