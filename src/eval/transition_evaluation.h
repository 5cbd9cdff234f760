#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion {
class ProgressBar;
}
namespace phasefusion::model {
class TextToMotion;
}
namespace phasefusion::phase {
class PhaseCodec;
}

namespace phasefusion::eval {

// The transition table of `phasefusion evaluate` (issue 18; paper table 5 / fig. 5 and FlowMDM's
// jerk metrics): caption pairs of the split joined as `generate --then` does, in four ways (a cut
// or the default 30-frame blend, each with and without the start pose), against real joins (the
// middle frame of real takes: two consecutive windows of one take). Per way: the position step at
// the join, FlowMDM's Peak Jerk and Area Under Jerk over `jerk_window` frames centred on the join
// (AUJ against the jerk level of the real clips), the paper's PAE reconstruction error over the
// PAE's training window centred on the join (when a PAE with its encoder is given), and the foot
// skating ratio in the jerk window and over the whole motion. Loops of the first captions: the
// seam error against a real frame step.
struct TransitionEvalOptions {
    int segment_frames = 80;  // each side of a join, model frames (20 fps)
    int jerk_window    = 30;  // FlowMDM's BABEL window; HumanML3D's is 60
    int steps          = 50;
    double guidance    = 2.5;
    int loops          = 16;  // captions generated as loops
    uint64_t seed      = 0;
    int threads        = 0;
};

struct RealTakes {
    std::vector<motion::FeatureFrames> features;  // raw, 20 fps
    std::vector<motion::JointPositions> joints;
};

// Generations it makes: 4 per pair plus options.loops (for a progress bar's total).
int transition_generations(int n_pairs, const TransitionEvalOptions& options);

// `pae` may be null (no PAE reconstruction column). `bar` advances once per generation.
nlohmann::json evaluate_transitions(const model::TextToMotion& gen, const phase::PhaseCodec* pae,
                                    const std::vector<std::pair<std::string, std::string>>& pairs,
                                    const RealTakes& real, const TransitionEvalOptions& options,
                                    ProgressBar& bar);

// The table in Markdown from evaluate_transitions' JSON.
std::string transition_markdown(const nlohmann::json& transitions);

}  // namespace phasefusion::eval
