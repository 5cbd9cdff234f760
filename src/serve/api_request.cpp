#include "serve/api_request.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"
#include "core/strict_json.h"

namespace phasefusion::serve {
using nlohmann::json;

namespace {

// A body nests 4 levels (the object, "prompts", a prompt, its "mix"), as a timeline does: deeper
// bodies and repeated keys are refused while parsing (core/strict_json.h), before anything writes
// the JSON out again (the timeline parser below reads it re-dumped, which hid repeated keys and,
// 16,000 levels deep, overflowed the stack).
constexpr int kMaxBodyDepth = 8;

json parse_body_object(const std::string& body) {
    json j;
    try {
        j = parse_strict_json(body, "", kMaxBodyDepth,
                              "a request has at most 4 (the object, prompts, a prompt, its mix)");
    } catch (const Error& e) {
        if (!e.where().field.empty()) throw;  // too deep, or a repeated key: the field is named
        const std::string prefix = "not valid JSON: ", m = e.message();
        PF_FAIL_INPUT((Where{"", 0, "body"}), "not JSON: {}",
                      m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
    }
    PF_EXPECT_INPUT(j.is_object(), (Where{"", 0, "body"}), "must be a JSON object, got {}", j.type_name());
    return j;
}

// Code points, not bytes: a limit in characters should not halve for accented text.
size_t utf8_length(const std::string& s) {
    return static_cast<size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

void check_text(const std::string& text, const std::string& field, const ServeLimits& limits) {
    PF_EXPECT_INPUT(utf8_length(text) <= limits.max_text_chars, (Where{"", 0, field}),
                    "at most {} characters, got {}", limits.max_text_chars, utf8_length(text));
}

template <class T>
T read_field(const json& j, const char* key, T lo, T hi, const char* prefix = "") {
    const json& v           = j.at(key);
    const std::string field = std::string(prefix) + key;
    PF_EXPECT_INPUT(json_fits<T>(v), (Where{"", 0, field}), "wrong type: expected {}, got {}",
                    std::is_integral_v<T> ? "an integer" : "a number", v.dump());
    const T x = v.get<T>();
    PF_EXPECT_INPUT(x >= lo && x <= hi, (Where{"", 0, field}), "must be in [{}, {}], got {}", lo, hi, x);
    return x;
}

// The timeline parser reports "segments[1].seconds"; the request calls them prompts.
Error renamed(const Error& e) {
    std::string field = e.where().field;
    if (field.rfind("segments", 0) == 0) field = "prompts" + field.substr(8);
    return Error(e.kind(), Where{"", 0, field}, e.message());
}

}  // namespace

GenerateCall parse_generate_call(const std::string& body, const ServeLimits& limits) {
    json j = parse_body_object(body);
    GenerateCall call;
    auto& s = call.settings;
    if (j.contains("format")) {
        PF_EXPECT_INPUT(j["format"].is_string() && format_from_name(j["format"].get<std::string>()),
                        (Where{"", 0, "format"}), "must be \"json\", \"bvh\", \"npy\" or \"glb\", got {}",
                        j["format"].dump());
        call.format = format_from_name(j["format"].get<std::string>());
        j.erase("format");
    }
    if (j.contains("steps")) {
        s.steps = read_field<int>(j, "steps", 1, limits.max_steps);
        j.erase("steps");
    }
    if (j.contains("sampler")) {
        PF_EXPECT_INPUT(j["sampler"] == "ddim", (Where{"", 0, "sampler"}),
                        "only \"ddim\" is served (ddpm runs 1000 steps, over the limit of {}), got {}",
                        limits.max_steps, j["sampler"].dump());
        j.erase("sampler");
    }
    if (j.contains("eta")) {
        s.eta = read_field<double>(j, "eta", 0.0, 1.0);
        j.erase("eta");
    }
    if (j.contains("pose_guidance")) {
        s.pose_guidance = read_field<double>(j, "pose_guidance", 0.0, 20.0);
        j.erase("pose_guidance");
    }
    PF_EXPECT_INPUT(j.contains("prompts"), (Where{"", 0, "prompts"}),
                    "missing: an array of prompts [{{\"text\": ..., \"seconds\": ...}}]");
    PF_EXPECT_INPUT(j["prompts"].is_array(), (Where{"", 0, "prompts"}), "must be an array, got {}",
                    j["prompts"].type_name());
    PF_EXPECT_INPUT(!j["prompts"].empty() && j["prompts"].size() <= static_cast<size_t>(limits.max_prompts),
                    (Where{"", 0, "prompts"}), "1 to {} prompts, got {}", limits.max_prompts,
                    j["prompts"].size());
    PF_EXPECT_INPUT(!j.contains("segments"), (Where{"", 0, "segments"}),
                    "unknown field (the request's are prompts)");
    // A prompt without a length runs kDefaultSegmentSeconds, as `generate` does without --seconds.
    for (auto& p : j["prompts"])
        if (p.is_object() && !p.contains("seconds") && !p.contains("frames"))
            p["seconds"] = model::kDefaultSegmentSeconds;
    j["segments"] = std::move(j["prompts"]);
    j.erase("prompts");
    try {
        call.timeline = compose::parse_timeline_json(j.dump(), "");
    } catch (const Error& e) {
        throw renamed(e);
    }
    const auto& tl = call.timeline;
    const model::GenerateSettings defaults;
    s.fps          = tl.fps.value_or(defaults.fps);
    s.tempo        = tl.tempo.value_or(defaults.tempo);
    s.seed         = tl.seed.value_or(defaults.seed);
    s.guidance     = tl.guidance.value_or(defaults.guidance);
    s.blend_frames = tl.blend_frames.value_or(-1);
    s.loop         = tl.loop;
    s.in_place     = tl.in_place;
    s.cleanup      = tl.cleanup;
    PF_EXPECT_INPUT(s.fps >= limits.min_fps && s.fps <= limits.max_fps, (Where{"", 0, "fps"}),
                    "must be in [{}, {}], got {}", limits.min_fps, limits.max_fps, s.fps);
    double total = 0;
    for (size_t i = 0; i < tl.segments.size(); ++i) {
        const auto& seg          = tl.segments[i];
        const std::string prefix = "prompts[" + std::to_string(i) + "]";
        check_text(seg.text, prefix + ".text", limits);
        if (seg.mix) check_text(seg.mix->text, prefix + ".mix.text", limits);
        const double seconds = seg.frames > 0    ? seg.frames / s.fps
                               : seg.seconds > 0 ? seg.seconds
                                                 : model::kDefaultSegmentSeconds;
        PF_EXPECT_INPUT(seconds <= limits.max_seconds,
                        (Where{"", 0, prefix + (seg.frames > 0 ? ".frames" : ".seconds")}),
                        "at most {} s a prompt, got {} s", limits.max_seconds, seconds);
        total += seconds;
    }
    PF_EXPECT_INPUT(total <= limits.max_total_seconds, (Where{"", 0, "prompts"}),
                    "at most {} s in all, got {} s", limits.max_total_seconds, total);
    return call;
}

StreamCall parse_stream_call(const std::string& body, const ServeLimits& limits, bool prompt_only) {
    const json j = parse_body_object(body);
    StreamCall c;
    std::vector<std::string> known = {"text", "seed", "guidance"};
    if (!prompt_only) known.insert(known.end(), {"fps", "tempo", "steps", "segment_seconds"});
    for (const auto& [key, _] : j.items())
        PF_EXPECT_INPUT(std::find(known.begin(), known.end(), key) != known.end(), (Where{"", 0, key}),
                        "unknown field");
    PF_EXPECT_INPUT(j.contains("text") && j["text"].is_string(), (Where{"", 0, "text"}),
                    "missing or not a string: what the motion should be");
    c.text = j["text"].get<std::string>();
    const bool empty =
        std::all_of(c.text.begin(), c.text.end(), [](unsigned char ch) { return std::isspace(ch); });
    PF_EXPECT_INPUT(!empty, (Where{"", 0, "text"}), "empty");
    check_text(c.text, "text", limits);
    if (j.contains("seed")) {
        c.seed = static_cast<uint64_t>(
            read_field<long long>(j, "seed", 0, static_cast<long long>(compose::kTimelineMaxSeed)));
        c.has_seed = true;
    }
    if (j.contains("guidance"))
        c.guidance = read_field<double>(j, "guidance", 0.0, compose::kTimelineMaxGuidance);
    if (j.contains("fps")) c.fps = read_field<double>(j, "fps", limits.min_fps, limits.max_fps);
    if (j.contains("tempo"))
        c.tempo = read_field<double>(j, "tempo", compose::kTimelineMinTempo, compose::kTimelineMaxTempo);
    if (j.contains("steps")) c.steps = read_field<int>(j, "steps", 1, limits.max_steps);
    if (j.contains("segment_seconds"))
        c.segment_seconds = read_field<double>(j, "segment_seconds", 2.0, limits.max_seconds);
    return c;
}

int segment_frames(const StreamCall& c) {
    return std::max(2, static_cast<int>(std::lround(c.segment_seconds * c.fps)));
}

std::optional<model::MotionFormat> format_from_name(const std::string& name) {
    if (name == "json") return model::MotionFormat::Json;
    if (name == "bvh") return model::MotionFormat::Bvh;
    if (name == "npy") return model::MotionFormat::Npy;
    if (name == "glb") return model::MotionFormat::Glb;
    return std::nullopt;
}

std::optional<model::MotionFormat> format_from_accept(const std::string& accept) {
    if (accept.empty()) return model::MotionFormat::Json;
    // The first media type we write, in the header's order (q-values are not weighed).
    size_t pos = 0;
    while (pos <= accept.size()) {
        size_t end = accept.find(',', pos);
        if (end == std::string::npos) end = accept.size();
        std::string type = accept.substr(pos, end - pos);
        type             = type.substr(0, type.find(';'));
        type.erase(
            std::remove_if(type.begin(), type.end(), [](unsigned char ch) { return std::isspace(ch); }),
            type.end());
        std::transform(type.begin(), type.end(), type.begin(),
                       [](unsigned char ch) { return std::tolower(ch); });
        if (type == "application/json" || type == "*/*" || type == "application/*")
            return model::MotionFormat::Json;
        if (type == "application/x-bvh" || type == "text/plain" || type == "text/*")
            return model::MotionFormat::Bvh;
        if (type == "application/x-npy" || type == "application/octet-stream")
            return model::MotionFormat::Npy;
        if (type == "model/gltf-binary") return model::MotionFormat::Glb;
        pos = end + 1;
    }
    return std::nullopt;
}

const char* content_type_of(model::MotionFormat format) {
    switch (format) {
        case model::MotionFormat::Bvh:
            return "application/x-bvh";
        case model::MotionFormat::Npy:
            return "application/x-npy";
        case model::MotionFormat::Glb:
            return "model/gltf-binary";
        case model::MotionFormat::Json:
            break;
    }
    return "application/json";
}

}  // namespace phasefusion::serve
