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
    uint64_t seed   = 0;
    bool has_seed   = false;
    double guidance = 2.5;
    double fps = 20, tempo = 1;
    int steps              = model::kDefaultSteps;
    double segment_seconds = model::kDefaultSegmentSeconds;
};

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
