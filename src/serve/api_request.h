#pragma once

#include <optional>
#include <string>

#include "compose/timeline.h"
#include "model/generate_settings.h"
#include "model/generation_output.h"
#include "serve/serve_limits.h"

namespace phasefusion::serve {

// The body of POST /v1/generate (docs/serve.md): the prompts and settings `generate` takes.
struct GenerateCall {
    compose::Timeline timeline;
    model::GenerateSettings settings;
    std::optional<model::MotionFormat> format;  // the body's "format"; unset: the Accept header's
};

// The body of POST /v1/streams and POST /v1/streams/{id}/prompt.
struct StreamCall {
    std::string text;
    uint64_t seed          = model::kDefaultSeed;
    bool has_seed          = false;
    double guidance        = model::kDefaultGuidance;
    double fps             = model::kDefaultFps;
    double tempo           = model::kDefaultTempo;
    int steps              = model::kDefaultSteps;
    double segment_seconds = model::kDefaultSegmentSeconds;
};

// A stream's segment, in output frames.
int segment_frames(const StreamCall& call);

// Strict: one JSON object, every field its JSON type, unknown keys and values outside the limits
// are BadInput naming the field path ("prompts[1].seconds"). Not JSON at all: BadInput with field
// "body" (the server answers bad_json for it).
GenerateCall parse_generate_call(const std::string& body, const ServeLimits& limits);
// `prompt_only`: the prompt route, which takes text, seed and guidance only.
StreamCall parse_stream_call(const std::string& body, const ServeLimits& limits, bool prompt_only);

// "json", "bvh", "npy"; unset for anything else.
std::optional<model::MotionFormat> format_from_name(const std::string& name);
// The format an Accept header asks for: unset when it names nothing we write (and is not */*).
// An empty header is JSON.
std::optional<model::MotionFormat> format_from_accept(const std::string& accept);
const char* content_type_of(model::MotionFormat format);

}  // namespace phasefusion::serve
