// serve::parse_generate_call (the body of POST /v1/generate, docs/serve.md) with the default
// ServeLimits, then what an accepted request promises: the settings inside the limits, the
// timeline valid and within the request limits.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "compose/timeline.h"
#include "fuzz_common.h"
#include "serve/api_request.h"
#include "serve/serve_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    const std::string body(reinterpret_cast<const char*>(data), size);
    const serve::ServeLimits limits;
    return fuzz::run_one([&] {
        const serve::GenerateCall call = serve::parse_generate_call(body, limits);
        const auto& s                  = call.settings;
        const auto& tl                 = call.timeline;
        if (s.steps < 1 || s.steps > limits.max_steps) fuzz::fail("steps outside [1, max_steps]");
        if (!(s.eta >= 0 && s.eta <= 1)) fuzz::fail("eta outside [0, 1]");
        if (!(s.pose_guidance >= 0 && s.pose_guidance <= 20)) fuzz::fail("pose_guidance outside [0, 20]");
        if (!(s.fps >= limits.min_fps && s.fps <= limits.max_fps)) fuzz::fail("fps outside the limits");
        if (!(s.tempo >= compose::kTimelineMinTempo && s.tempo <= compose::kTimelineMaxTempo))
            fuzz::fail("tempo outside [0.5, 2]");
        if (!(s.guidance >= 0 && s.guidance <= compose::kTimelineMaxGuidance))
            fuzz::fail("guidance outside [0, 20]");
        if (s.seed > compose::kTimelineMaxSeed) fuzz::fail("seed above 2^62");
        if (s.blend_frames < -1 || s.blend_frames > compose::kTimelineMaxBlendFrames)
            fuzz::fail("blend_frames outside [-1, 200]");
        if (tl.segments.empty() || tl.segments.size() > static_cast<size_t>(limits.max_prompts))
            fuzz::fail("prompt count outside [1, max_prompts]");
        if (s.loop && tl.segments.size() != 1) fuzz::fail("loop with more than one prompt");
        if (s.in_place && !s.loop) fuzz::fail("in_place without loop");
        try {
            compose::validate_timeline(tl);
        } catch (const Error& e) {
            std::fprintf(stderr, "validate_timeline refused: %s\n", e.what());
            fuzz::fail("validate_timeline refuses an accepted request's timeline");
        }
        double total = 0;
        for (const auto& seg : tl.segments) {
            if ((seg.seconds > 0) == (seg.frames > 0)) fuzz::fail("a prompt without exactly one length");
            const double seconds = seg.frames > 0 ? seg.frames / s.fps : seg.seconds;
            if (!(seconds <= limits.max_seconds)) fuzz::fail("a prompt longer than max_seconds");
            total += seconds;
            try {
                (void)compose::segment_frames(seg, s.fps);
            } catch (const Error& e) {
                std::fprintf(stderr, "segment_frames refused: %s\n", e.what());
                fuzz::fail("segment_frames throws on an accepted prompt");
            }
        }
        if (!(total <= limits.max_total_seconds)) fuzz::fail("prompts longer than max_total_seconds");
    });
}
