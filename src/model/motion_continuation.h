#pragma once

#include <vector>

#include "model/text_to_motion.h"
#include "motion/joint_positions.h"

namespace phasefusion::model {

// Where a motion goes on from: one of its frames, as the raw feature frame at the model's own fps
// (what GenerateRequest::start_pose takes) and its joints (where the root stands and faces).
struct ContinuationPoint {
    std::vector<float> features;    // [D], increments per model frame
    motion::JointPositions joints;  // [1, J, 3], metres
};

// Frame `frame` of generated motion at `fps` and `tempo` (its features hold increments per output
// frame; they are scaled back to model frames).
ContinuationPoint continuation_point(const GeneratedMotion& motion, int frame, double tempo);

// One more prompt after `from`, as `generate --then` samples each later segment: conditioned on
// the pose it starts from with `options.pose_guidance` and with no lead-in. The root is placed so
// that the new motion's frame 0 stands and faces where `from` does (compose::continue_from), and
// frame 0, which is that pose again, is left out: the result's first frame is the one after
// `from`, and it has `next.n_frames` frames. One diffusion call (two with a mix); nothing before
// `from` is regenerated. What --then also does and this cannot, since the frames before `from`
// are fixed: cross-fade the two phase signals over a window around the join. `options` gives
// fps, tempo, sampler and threads; its segments, loop and start pose are ignored.
GeneratedMotion continue_motion(const TextToMotion& model, const ContinuationPoint& from,
                                const PromptSegment& next, const GenerateRequest& options);

}  // namespace phasefusion::model
