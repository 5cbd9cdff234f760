#include "model/generate_settings.h"

#include <algorithm>
#include <cmath>

namespace phasefusion::model {

GenerateRequest request_from_timeline(const compose::Timeline& tl, const GenerateSettings& s, int sample) {
    const uint64_t base = s.seed + static_cast<uint64_t>(sample);
    GenerateRequest q;
    for (size_t k = 0; k < tl.segments.size(); ++k) {
        const auto& seg = tl.segments[k];
        PromptSegment p;
        p.text         = seg.text;
        p.n_frames     = seg.frames > 0 || seg.seconds > 0
                             ? compose::segment_frames(seg, s.fps)
                             : std::max(1, static_cast<int>(std::lround(kDefaultSegmentSeconds * s.fps)));
        p.seed         = seg.seed ? *seg.seed + static_cast<uint64_t>(sample) : base + k;
        p.guidance     = seg.guidance ? *seg.guidance : s.guidance;
        p.blend_frames = seg.blend_frames ? *seg.blend_frames : -1;
        if (seg.mix) {
            p.mix_text   = seg.mix->text;
            p.mix_weight = seg.mix->weight;
        }
        q.segments.push_back(p);
    }
    q.fps           = s.fps;
    q.tempo         = s.tempo;
    q.loop          = s.loop;
    q.in_place      = s.in_place;
    q.cleanup       = s.cleanup;
    q.join_pose     = s.join_pose;
    q.pose_guidance = s.pose_guidance;
    q.blend_frames  = s.blend_frames;
    q.ddpm          = s.ddpm;
    q.steps         = s.steps;
    q.eta           = s.eta;
    q.period        = s.period;
    q.threads       = s.threads;
    q.path          = tl.path;
    q.arrive        = tl.arrive;
    q.keyframes     = tl.keyframes;
    return q;
}

}  // namespace phasefusion::model
