// compose::parse_timeline_json (the `generate --timeline` file, docs/formats.md), then what a valid
// timeline promises: validate_timeline accepts it, timeline_to_json writes it so that the parser
// reads the same timeline back (timeline.h: "parse(to_json(t)) == t for every valid t"), and every
// segment has a usable length in frames.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "compose/timeline.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    const std::string text(reinterpret_cast<const char*>(data), size);
    return fuzz::run_one([&] {
        const compose::Timeline t = compose::parse_timeline_json(text, "fuzz.json");
        if (t.segments.empty() || t.segments.size() > static_cast<size_t>(compose::kTimelineMaxSegments))
            fuzz::fail("accepted a timeline with 0 or more than 256 segments");
        try {
            compose::validate_timeline(t, "fuzz.json");
        } catch (const Error& e) {
            std::fprintf(stderr, "validate_timeline refused: %s\n", e.what());
            fuzz::fail("validate_timeline refuses what parse_timeline_json accepted");
        }
        std::string j1;
        compose::Timeline again;
        try {
            j1    = compose::timeline_to_json(t);
            again = compose::parse_timeline_json(j1, "fuzz.json (timeline_to_json)");
        } catch (const Error& e) {
            std::fprintf(stderr, "round trip refused: %s\n%s\n", e.what(), j1.c_str());
            fuzz::fail("parse_timeline_json(timeline_to_json(t)) throws");
        }
        if (!(again == t)) {
            std::fprintf(stderr, "%s\n", j1.c_str());
            fuzz::fail("timeline_to_json round trip differs");
        }
        if (compose::timeline_to_json(again) != j1) fuzz::fail("timeline_to_json is not canonical");
        const double fps = t.fps.value_or(20);
        for (const auto& s : t.segments) {
            if ((s.seconds > 0) == (s.frames > 0)) fuzz::fail("a segment without exactly one length");
            try {
                const int n = compose::segment_frames(s, fps);
                if (n < 1 || n > 3600 * 240) fuzz::fail("segment_frames out of range");
            } catch (const Error& e) {
                std::fprintf(stderr, "segment_frames refused: %s\n", e.what());
                fuzz::fail("segment_frames throws on a valid segment");
            }
        }
    });
}
