#pragma once

#include <cstdint>
#include <string>

#include "compose/timeline.h"
#include "model/text_to_motion.h"

namespace phasefusion::model {

// A segment with no length runs this long (the HumanML3D clips' longest, 196 frames at 20 fps).
inline constexpr double kDefaultSegmentSeconds = 9.8;

// The settings of one `generate` run beside its prompts, already merged from wherever they came
// from (flags over a timeline file's top level for the CLI, the JSON body for the server).
struct GenerateSettings {
    double fps           = kDefaultFps;
    double tempo         = kDefaultTempo;
    uint64_t seed        = kDefaultSeed;
    double guidance      = kDefaultGuidance;
    int blend_frames     = -1;
    bool loop            = false;
    bool in_place        = false;
    bool join_pose       = true;
    double pose_guidance = kDefaultPoseGuidance;
    bool ddpm            = false;
    int steps            = kDefaultSteps;
    double eta           = 0;
    double period        = 0;
    int threads          = 0;
    bool cleanup         = true;
};

// The request `generate` runs for sample `sample` (0-based) of a timeline: each segment's length
// at the fps (kDefaultSegmentSeconds when it has none), its seed (its own + sample, else seed +
// sample + index), guidance, join window and mix. The CLI and the server both build their requests
// here, so that the same prompts and seed give the same motion. start_pose and on_step stay unset.
GenerateRequest request_from_timeline(const compose::Timeline& timeline, const GenerateSettings& settings,
                                      int sample = 0);

}  // namespace phasefusion::model
