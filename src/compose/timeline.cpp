#include "compose/timeline.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string_view>

#include "core/atomic_file.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/strict_json.h"

namespace phasefusion::compose {
namespace {

using nlohmann::json;

constexpr std::array<std::string_view, 12> kTopKeys     = {"fps",          "tempo", "seed",     "guidance",
                                                           "blend_frames", "loop",  "in_place", "cleanup",
                                                           "segments",     "path",  "arrive",   "keyframes"};
constexpr std::array<std::string_view, 2> kPathKeys     = {"points", "times"};
constexpr std::array<std::string_view, 3> kArriveKeys   = {"x", "z", "heading"};
constexpr std::array<std::string_view, 2> kKeyframeKeys = {"frame", "joints"};
constexpr std::array<std::string_view, 7> kSegmentKeys  = {"text",     "seconds",      "frames", "seed",
                                                           "guidance", "blend_frames", "mix"};
constexpr std::array<std::string_view, 2> kMixKeys      = {"text", "weight"};

std::string join_path(const std::string& base, std::string_view key) {
    return base.empty() ? std::string(key) : base + "." + std::string(key);
}

std::string segment_path(size_t index) {
    return fmt::format("segments[{}]", index);
}

// The offending value as the user wrote it, short enough for one error line.
std::string shown(const json& v) {
    std::string s = v.dump();
    return s.size() <= 40 ? s : s.substr(0, 37) + "...";
}

size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0]      = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j]          = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1 : 0)});
            diag            = up;
        }
    }
    return row[b.size()];
}

void check_keys(const json& object, std::span<const std::string_view> allowed, const std::string& base,
                const std::string& source) {
    for (const auto& [key, _] : object.items()) {
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
        std::string_view best;
        size_t best_distance = 3;  // further than 2 edits is a different word, not a typo
        for (std::string_view k : allowed) {
            const size_t d = edit_distance(key, k);
            if (d < best_distance) best_distance = d, best = k;
        }
        std::string list;
        for (std::string_view k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
        PF_FAIL_INPUT((Where{source, 0, join_path(base, key)}), "unknown key{}; allowed: {}",
                      best.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", best), list);
    }
}

double read_number(const json& v, const std::string& source, const std::string& field, const char* range) {
    PF_EXPECT_INPUT(json_fits<double>(v), (Where{source, 0, field}), "must be a number in {}, got {}", range,
                    shown(v));
    return v.get<double>();
}

int read_int(const json& v, const std::string& source, const std::string& field, const char* range) {
    PF_EXPECT_INPUT(json_fits<int>(v), (Where{source, 0, field}), "must be a JSON integer in {}, got {}",
                    range, shown(v));
    return v.get<int>();
}

// Not json_fits<uint64_t>: its signed branch compares a negative long long against an unsigned
// minimum, which converts -1 to 2^64 - 1 and lets it through. nlohmann parses every non-negative
// integer literal in range as unsigned, so that is the one type a seed may come as.
uint64_t read_seed(const json& v, const std::string& source, const std::string& field) {
    PF_EXPECT_INPUT(v.is_number_unsigned(), (Where{source, 0, field}),
                    "must be a JSON integer in [0, 2^62], got {}", shown(v));
    return v.get<uint64_t>();
}

bool read_bool(const json& v, const std::string& source, const std::string& field) {
    PF_EXPECT_INPUT(v.is_boolean(), (Where{source, 0, field}), "must be true or false, got {}", shown(v));
    return v.get<bool>();
}

std::string read_text(const json& v, const std::string& source, const std::string& field) {
    PF_EXPECT_INPUT(v.is_string(), (Where{source, 0, field}), "must be a string (the prompt), got {}",
                    shown(v));
    return v.get<std::string>();
}

// A timeline nests 4 levels (the object, "segments", a segment, its "mix"); deeper input is refused
// while it is parsed (core/strict_json.h; a "mix" of 100,000 nested arrays was a segfault in
// `generate --timeline`, fuzz/regressions/timeline/), and so are repeated keys.
constexpr int kMaxJsonDepth = 8;

json parse_json_object(const std::string& text, const std::string& source) {
    const json j = parse_strict_json(
        text, source, kMaxJsonDepth,
        "a timeline has at most 5 (the object, keyframes, a keyframe, its joints, a joint)");
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, ""}),
                    "expected one JSON object with a \"segments\" array, got {}", shown(j));
    return j;
}

MixSpec read_mix(const json& j, const std::string& source, const std::string& path) {
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, path}),
                    "must be an object {{\"text\": ..., \"weight\": 0..1}}, got {}", shown(j));
    check_keys(j, kMixKeys, path, source);
    PF_EXPECT_INPUT(j.contains("text"), (Where{source, 0, join_path(path, "text")}),
                    "missing: the prompt to mix in");
    MixSpec mix;
    mix.text = read_text(j["text"], source, join_path(path, "text"));
    if (j.contains("weight"))
        mix.weight = read_number(j["weight"], source, join_path(path, "weight"), "[0, 1]");
    return mix;
}

PathSpec read_path(const json& j, const std::string& source, const std::string& path) {
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, path}),
                    "must be an object {{\"points\": [[x, z], ...], \"times\": [...]}}, got {}", shown(j));
    check_keys(j, kPathKeys, path, source);
    const std::string points = join_path(path, "points");
    PF_EXPECT_INPUT(j.contains("points"), (Where{source, 0, points}),
                    "missing: the path's points [[x, z], ...] in metres");
    PF_EXPECT_INPUT(j["points"].is_array(), (Where{source, 0, points}),
                    "must be an array of points [x, z], got {}", shown(j["points"]));
    PF_EXPECT_INPUT(j["points"].size() <= static_cast<size_t>(kTimelineMaxPathPoints),
                    (Where{source, 0, points}), "at most {} points, got {}", kTimelineMaxPathPoints,
                    j["points"].size());
    PathSpec spec;
    for (size_t i = 0; i < j["points"].size(); ++i) {
        const json& p           = j["points"][i];
        const std::string field = fmt::format("{}[{}]", points, i);
        PF_EXPECT_INPUT(p.is_array() && p.size() == 2 && json_fits<double>(p[0]) && json_fits<double>(p[1]),
                        (Where{source, 0, field}), "must be a point [x, z] of two numbers (metres), got {}",
                        shown(p));
        spec.points.push_back({p[0].get<double>(), p[1].get<double>()});
    }
    if (j.contains("times")) {
        const std::string times = join_path(path, "times");
        PF_EXPECT_INPUT(j["times"].is_array(), (Where{source, 0, times}),
                        "must be an array of seconds, one per point, got {}", shown(j["times"]));
        for (size_t i = 0; i < j["times"].size(); ++i)
            spec.times.push_back(
                read_number(j["times"][i], source, fmt::format("{}[{}]", times, i), "seconds >= 0"));
    }
    return spec;
}

ArriveSpec read_arrive(const json& j, const std::string& source) {
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, "arrive"}),
                    "must be an object {{\"x\": ..., \"z\": ..., \"heading\": degrees}}, got {}", shown(j));
    check_keys(j, kArriveKeys, "arrive", source);
    ArriveSpec a;
    for (const char* key : {"x", "z"})
        PF_EXPECT_INPUT(j.contains(key), (Where{source, 0, join_path("arrive", key)}),
                        "missing: where the take ends, metres");
    a.x = read_number(j["x"], source, "arrive.x", "metres");
    a.z = read_number(j["z"], source, "arrive.z", "metres");
    if (j.contains("heading")) a.heading = read_number(j["heading"], source, "arrive.heading", "degrees");
    return a;
}

std::vector<KeyframeSpec> read_keyframes(const json& j, const std::string& source) {
    PF_EXPECT_INPUT(j.is_array(), (Where{source, 0, "keyframes"}),
                    "must be an array of {{\"frame\": N, \"joints\": [[x, y, z] x 22]}}, got {}", shown(j));
    PF_EXPECT_INPUT(j.size() <= static_cast<size_t>(kTimelineMaxKeyframes), (Where{source, 0, "keyframes"}),
                    "at most {} keyframes, got {}", kTimelineMaxKeyframes, j.size());
    std::vector<KeyframeSpec> out;
    for (size_t i = 0; i < j.size(); ++i) {
        const std::string path = fmt::format("keyframes[{}]", i);
        const json& k          = j[i];
        PF_EXPECT_INPUT(k.is_object(), (Where{source, 0, path}),
                        "must be an object {{\"frame\": N, \"joints\": [[x, y, z] x 22]}}, got {}", shown(k));
        check_keys(k, kKeyframeKeys, path, source);
        for (const char* key : {"frame", "joints"})
            PF_EXPECT_INPUT(k.contains(key), (Where{source, 0, join_path(path, key)}), "missing");
        KeyframeSpec spec;
        spec.frame = read_int(k["frame"], source, join_path(path, "frame"), "[0, the take's last frame]");
        const json& joints  = k["joints"];
        const std::string f = join_path(path, "joints");
        PF_EXPECT_INPUT(joints.is_array() && joints.size() == kKeyPoseJoints, (Where{source, 0, f}),
                        "must be {} joints [x, y, z] (metres, Y up, the SMPL-22 order), got {}",
                        kKeyPoseJoints, shown(joints));
        for (size_t n = 0; n < joints.size(); ++n) {
            const json& p = joints[n];
            PF_EXPECT_INPUT(p.is_array() && p.size() == 3 && json_fits<double>(p[0]) &&
                                json_fits<double>(p[1]) && json_fits<double>(p[2]),
                            (Where{source, 0, fmt::format("{}[{}]", f, n)}), "must be [x, y, z], got {}",
                            shown(p));
            for (int c = 0; c < 3; ++c) spec.joints.push_back(p[c].get<double>());
        }
        out.push_back(std::move(spec));
    }
    return out;
}

TimelineSegment read_segment(const json& j, size_t index, const std::string& source) {
    const std::string path = segment_path(index);
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, path}),
                    "must be an object {{\"text\": ..., \"seconds\" or \"frames\": ...}}, got {}", shown(j));
    check_keys(j, kSegmentKeys, path, source);
    auto field = [&](std::string_view key) { return join_path(path, key); };
    TimelineSegment s;
    PF_EXPECT_INPUT(j.contains("text"), (Where{source, 0, field("text")}), "missing: the segment's prompt");
    s.text = read_text(j["text"], source, field("text"));
    // 0 stands for "unset" in the struct, so an explicit 0 must be refused here, where the key is
    // still known to be present.
    if (j.contains("seconds")) {
        s.seconds = read_number(j["seconds"], source, field("seconds"), "(0, 3600]");
        PF_EXPECT_INPUT(s.seconds > 0, (Where{source, 0, field("seconds")}), "must be in (0, 3600], got {}",
                        shown(j["seconds"]));
    }
    if (j.contains("frames")) {
        s.frames = read_int(j["frames"], source, field("frames"), "[1, 72000]");
        PF_EXPECT_INPUT(s.frames > 0, (Where{source, 0, field("frames")}), "must be in [1, 72000], got {}",
                        s.frames);
    }
    if (j.contains("seed")) s.seed = read_seed(j["seed"], source, field("seed"));
    if (j.contains("guidance")) s.guidance = read_number(j["guidance"], source, field("guidance"), "[0, 20]");
    if (j.contains("blend_frames"))
        s.blend_frames = read_int(j["blend_frames"], source, field("blend_frames"), "[0, 200]");
    if (j.contains("mix")) s.mix = read_mix(j["mix"], source, field("mix"));
    return s;
}

bool blank(const std::string& text) {
    return text.find_first_not_of(" \t\n\r\f\v") == std::string::npos;
}

bool valid_utf8(const std::string& text) {
    try {
        (void)json(text).dump();  // the strict writer refuses what it could not write back
        return true;
    } catch (const json::type_error&) {
        return false;
    }
}

void check_text(const std::string& text, const std::string& source, const std::string& field) {
    PF_EXPECT_INPUT(!blank(text), (Where{source, 0, field}), "must be a non-empty prompt, got \"{}\"", text);
    PF_EXPECT_INPUT(valid_utf8(text), (Where{source, 0, field}), "must be valid UTF-8");
}

// False for NaN, which every comparison fails.
bool in_range(double x, double lo, double hi) {
    return lo <= x && x <= hi;
}

void check_guidance(const std::optional<double>& g, const std::string& source, const std::string& field) {
    if (g)
        PF_EXPECT_INPUT(in_range(*g, 0, kTimelineMaxGuidance), (Where{source, 0, field}),
                        "must be in [0, 20], got {}", *g);
}

void check_blend(const std::optional<int>& b, const std::string& source, const std::string& field) {
    if (b)
        PF_EXPECT_INPUT(*b >= 0 && *b <= kTimelineMaxBlendFrames, (Where{source, 0, field}),
                        "must be in [0, 200] frames, got {}", *b);
}

void check_seed(const std::optional<uint64_t>& seed, const std::string& source, const std::string& field) {
    if (seed)
        PF_EXPECT_INPUT(*seed <= kTimelineMaxSeed, (Where{source, 0, field}), "must be in [0, 2^62], got {}",
                        *seed);
}

void validate_path(const PathSpec& p, const std::string& source, const std::string& base) {
    const std::string points = join_path(base, "points");
    PF_EXPECT_INPUT(p.points.size() >= 2 && p.points.size() <= static_cast<size_t>(kTimelineMaxPathPoints),
                    (Where{source, 0, points}), "a path has 2 to {} points [x, z], got {}",
                    kTimelineMaxPathPoints, p.points.size());
    for (size_t i = 0; i < p.points.size(); ++i) {
        const std::string field = fmt::format("{}[{}]", points, i);
        for (double v : p.points[i])
            PF_EXPECT_INPUT(in_range(v, -kTimelineMaxCoordinate, kTimelineMaxCoordinate),
                            (Where{source, 0, field}), "must be within 10000 m of the origin, got {}", v);
        if (i > 0)
            PF_EXPECT_INPUT(
                std::hypot(p.points[i][0] - p.points[i - 1][0], p.points[i][1] - p.points[i - 1][1]) > 1e-3,
                (Where{source, 0, field}), "is where {}[{}] is; consecutive points must differ", points,
                i - 1);
    }
    if (p.times.empty()) return;
    const std::string times = join_path(base, "times");
    PF_EXPECT_INPUT(p.times.size() == p.points.size(), (Where{source, 0, times}),
                    "needs one time per point: {} points, {} times", p.points.size(), p.times.size());
    PF_EXPECT_INPUT(p.times[0] == 0, (Where{source, 0, times + "[0]"}),
                    "must be 0: the take starts at the first point, got {}", p.times[0]);
    for (size_t i = 1; i < p.times.size(); ++i)
        PF_EXPECT_INPUT(
            p.times[i] > p.times[i - 1] && p.times[i] <= kTimelineMaxSeconds * kTimelineMaxSegments,
            (Where{source, 0, fmt::format("{}[{}]", times, i)}),
            "must be later than the time before it ({} s) and at most {} s, got {}", p.times[i - 1],
            kTimelineMaxSeconds * kTimelineMaxSegments, p.times[i]);
}

nlohmann::ordered_json path_to_json(const PathSpec& p) {
    nlohmann::ordered_json j;
    j["points"] = nlohmann::ordered_json::array();
    for (const auto& q : p.points) j["points"].push_back({q[0], q[1]});
    if (!p.times.empty()) j["times"] = p.times;
    return j;
}

nlohmann::ordered_json segment_to_json(const TimelineSegment& s) {
    nlohmann::ordered_json j;
    j["text"] = s.text;
    if (s.seconds != 0) j["seconds"] = s.seconds;
    if (s.frames != 0) j["frames"] = s.frames;
    if (s.seed) j["seed"] = *s.seed;
    if (s.guidance) j["guidance"] = *s.guidance;
    if (s.blend_frames) j["blend_frames"] = *s.blend_frames;
    if (s.mix) {
        j["mix"]["text"]   = s.mix->text;
        j["mix"]["weight"] = s.mix->weight;
    }
    return j;
}

}  // namespace

void validate_control(const Timeline& t, const std::string& source) {
    if (t.path) validate_path(*t.path, source, "path");
    PF_EXPECT_INPUT(!t.path || !t.loop, (Where{source, 0, "path"}),
                    "a loop stays where it is; a path and a loop cannot be combined");
    PF_EXPECT_INPUT(!t.arrive || !t.loop, (Where{source, 0, "arrive"}),
                    "a loop stays where it is; arrive and loop cannot be combined");
    PF_EXPECT_INPUT(!t.arrive || !t.path, (Where{source, 0, "arrive"}),
                    "the path's last point is where the take arrives; give a path or arrive, not both");
    if (t.arrive) {
        PF_EXPECT_INPUT(in_range(t.arrive->x, -kTimelineMaxCoordinate, kTimelineMaxCoordinate) &&
                            in_range(t.arrive->z, -kTimelineMaxCoordinate, kTimelineMaxCoordinate),
                        (Where{source, 0, "arrive"}), "x and z must be within 10000 m of the origin");
        if (t.arrive->heading)
            PF_EXPECT_INPUT(in_range(*t.arrive->heading, -360, 360), (Where{source, 0, "arrive.heading"}),
                            "must be degrees in [-360, 360], got {}", *t.arrive->heading);
    }
    PF_EXPECT_INPUT(t.keyframes.empty() || !t.loop, (Where{source, 0, "keyframes"}),
                    "a loop's last frame flows into its first; keyframes and a loop cannot be combined");
    PF_EXPECT_INPUT(t.keyframes.size() <= static_cast<size_t>(kTimelineMaxKeyframes),
                    (Where{source, 0, "keyframes"}), "at most {} keyframes, got {}", kTimelineMaxKeyframes,
                    t.keyframes.size());
    for (size_t i = 0; i < t.keyframes.size(); ++i) {
        const std::string path = fmt::format("keyframes[{}]", i);
        PF_EXPECT_INPUT(t.keyframes[i].frame >= 0, (Where{source, 0, path + ".frame"}),
                        "must be >= 0, got {}", t.keyframes[i].frame);
        PF_EXPECT_INPUT(t.keyframes[i].joints.size() == 3 * kKeyPoseJoints,
                        (Where{source, 0, path + ".joints"}), "must be {} joints [x, y, z]", kKeyPoseJoints);
        for (double v : t.keyframes[i].joints)
            PF_EXPECT_INPUT(in_range(v, -kTimelineMaxCoordinate, kTimelineMaxCoordinate),
                            (Where{source, 0, path + ".joints"}), "must be finite and within 10000 m, got {}",
                            v);
    }
}

void validate_timeline(const Timeline& t, const std::string& source) {
    if (t.fps)
        PF_EXPECT_INPUT(in_range(*t.fps, kTimelineMinFps, kTimelineMaxFps), (Where{source, 0, "fps"}),
                        "must be in [1, 240] frames per second, got {}", *t.fps);
    if (t.tempo)
        PF_EXPECT_INPUT(in_range(*t.tempo, kTimelineMinTempo, kTimelineMaxTempo), (Where{source, 0, "tempo"}),
                        "must be in [0.5, 2] (1: unchanged), got {}", *t.tempo);
    check_seed(t.seed, source, "seed");
    check_guidance(t.guidance, source, "guidance");
    check_blend(t.blend_frames, source, "blend_frames");
    PF_EXPECT_INPUT(!t.segments.empty(), (Where{source, 0, "segments"}),
                    "needs at least one segment {{\"text\": ..., \"seconds\" or \"frames\": ...}}");
    PF_EXPECT_INPUT(t.segments.size() <= static_cast<size_t>(kTimelineMaxSegments),
                    (Where{source, 0, "segments"}), "at most 256 segments, got {}", t.segments.size());
    PF_EXPECT_INPUT(!t.loop || t.segments.size() == 1, (Where{source, 0, "loop"}),
                    "a loop repeats one segment; this timeline has {} (remove \"loop\" or keep one segment)",
                    t.segments.size());
    PF_EXPECT_INPUT(!t.in_place || t.loop, (Where{source, 0, "in_place"}),
                    "only with \"loop\": true; set \"loop\": true or remove \"in_place\"");
    validate_control(t, source);
    for (size_t i = 0; i < t.segments.size(); ++i) {
        const TimelineSegment& s = t.segments[i];
        const std::string path   = segment_path(i);
        auto field               = [&](std::string_view key) { return join_path(path, key); };
        check_text(s.text, source, field("text"));
        if (s.seconds != 0)
            PF_EXPECT_INPUT(s.seconds > 0 && s.seconds <= kTimelineMaxSeconds,
                            (Where{source, 0, field("seconds")}), "must be in (0, 3600], got {}", s.seconds);
        if (s.frames != 0)
            PF_EXPECT_INPUT(s.frames > 0 && s.frames <= kTimelineMaxFrames,
                            (Where{source, 0, field("frames")}), "must be in [1, 72000], got {}", s.frames);
        PF_EXPECT_INPUT(s.seconds == 0 || s.frames == 0, (Where{source, 0, path}),
                        "has both \"seconds\" and \"frames\"; give exactly one");
        PF_EXPECT_INPUT(s.seconds != 0 || s.frames != 0, (Where{source, 0, path}),
                        "needs its length: exactly one of \"seconds\" (0, 3600] or \"frames\" [1, 72000]");
        check_seed(s.seed, source, field("seed"));
        check_guidance(s.guidance, source, field("guidance"));
        check_blend(s.blend_frames, source, field("blend_frames"));
        PF_EXPECT_INPUT(i > 0 || !s.blend_frames, (Where{source, 0, field("blend_frames")}),
                        "the first segment has no join before it; blend_frames is the join into a segment, "
                        "allowed from segments[1] on (the top-level blend_frames sets every join)");
        if (s.mix) {
            check_text(s.mix->text, source, field("mix.text"));
            PF_EXPECT_INPUT(in_range(s.mix->weight, 0, 1), (Where{source, 0, field("mix.weight")}),
                            "must be in [0, 1] (0: this segment's text only, 1: the mixed text only), got {}",
                            s.mix->weight);
        }
    }
}

Timeline parse_timeline_json(const std::string& text, const std::string& source) {
    const json j = parse_json_object(text, source);
    check_keys(j, kTopKeys, "", source);
    Timeline t;
    if (j.contains("fps")) t.fps = read_number(j["fps"], source, "fps", "[1, 240]");
    if (j.contains("tempo")) t.tempo = read_number(j["tempo"], source, "tempo", "[0.5, 2]");
    if (j.contains("seed")) t.seed = read_seed(j["seed"], source, "seed");
    if (j.contains("guidance")) t.guidance = read_number(j["guidance"], source, "guidance", "[0, 20]");
    if (j.contains("blend_frames"))
        t.blend_frames = read_int(j["blend_frames"], source, "blend_frames", "[0, 200]");
    if (j.contains("loop")) t.loop = read_bool(j["loop"], source, "loop");
    if (j.contains("in_place")) t.in_place = read_bool(j["in_place"], source, "in_place");
    if (j.contains("cleanup")) t.cleanup = read_bool(j["cleanup"], source, "cleanup");
    if (j.contains("path")) t.path = read_path(j["path"], source, "path");
    if (j.contains("arrive")) t.arrive = read_arrive(j["arrive"], source);
    if (j.contains("keyframes")) t.keyframes = read_keyframes(j["keyframes"], source);
    PF_EXPECT_INPUT(j.contains("segments"), (Where{source, 0, "segments"}),
                    "missing: an array of segments {{\"text\": ..., \"seconds\" or \"frames\": ...}}");
    const json& segments = j["segments"];
    PF_EXPECT_INPUT(segments.is_array(), (Where{source, 0, "segments"}),
                    "must be an array of segments, got {}", shown(segments));
    // Before the segments, so that the count is the one error an over-long file gets.
    PF_EXPECT_INPUT(segments.size() <= static_cast<size_t>(kTimelineMaxSegments),
                    (Where{source, 0, "segments"}), "at most 256 segments, got {}", segments.size());
    for (size_t i = 0; i < segments.size(); ++i) t.segments.push_back(read_segment(segments[i], i, source));
    validate_timeline(t, source);
    return t;
}

PathSpec parse_path_json(const std::string& text, const std::string& source) {
    const json j =
        parse_strict_json(text, source, kMaxJsonDepth, "a path has at most 3 (the object, points, a point)");
    PathSpec p = read_path(j, source, "");
    validate_path(p, source, "");
    return p;
}

PathSpec read_path_file(const std::filesystem::path& path) {
    std::error_code ec;
    PF_EXPECT_INPUT(!std::filesystem::is_directory(path, ec), (Where{path.string(), 0, ""}),
                    "is a folder; expected a path JSON file {{\"points\": [[x, z], ...]}}");
    std::string text;
    try {
        text = read_file(path);
    } catch (const Error& e) {
        PF_FAIL_INPUT((Where{path.string(), 0, ""}), "cannot read the path file: {}", e.message());
    }
    return parse_path_json(text, path.string());
}

Timeline read_timeline_file(const std::filesystem::path& path) {
    std::error_code ec;
    PF_EXPECT_INPUT(!std::filesystem::is_directory(path, ec), (Where{path.string(), 0, ""}),
                    "is a folder; expected a timeline JSON file");
    std::string text;
    try {
        text = read_file(path);
    } catch (const Error& e) {
        // Io would exit 2 as well, but a --timeline that cannot be opened is a wrong argument.
        PF_FAIL_INPUT((Where{path.string(), 0, ""}), "cannot read the timeline file: {}", e.message());
    }
    return parse_timeline_json(text, path.string());
}

std::string timeline_to_json(const Timeline& timeline) {
    validate_timeline(timeline);
    nlohmann::ordered_json j;
    if (timeline.fps) j["fps"] = *timeline.fps;
    if (timeline.tempo) j["tempo"] = *timeline.tempo;
    if (timeline.seed) j["seed"] = *timeline.seed;
    if (timeline.guidance) j["guidance"] = *timeline.guidance;
    if (timeline.blend_frames) j["blend_frames"] = *timeline.blend_frames;
    if (timeline.loop) j["loop"] = true;
    if (timeline.in_place) j["in_place"] = true;
    if (!timeline.cleanup) j["cleanup"] = false;
    if (timeline.path) j["path"] = path_to_json(*timeline.path);
    if (timeline.arrive) {
        j["arrive"]["x"] = timeline.arrive->x;
        j["arrive"]["z"] = timeline.arrive->z;
        if (timeline.arrive->heading) j["arrive"]["heading"] = *timeline.arrive->heading;
    }
    for (const KeyframeSpec& k : timeline.keyframes) {
        nlohmann::ordered_json key;
        key["frame"]  = k.frame;
        key["joints"] = nlohmann::ordered_json::array();
        for (size_t n = 0; n + 2 < k.joints.size(); n += 3)
            key["joints"].push_back({k.joints[n], k.joints[n + 1], k.joints[n + 2]});
        j["keyframes"].push_back(std::move(key));
    }
    j["segments"] = nlohmann::ordered_json::array();
    for (const TimelineSegment& s : timeline.segments) j["segments"].push_back(segment_to_json(s));
    // nlohmann writes doubles in the shortest form that reads back to the same value.
    return j.dump(2) + "\n";
}

int segment_frames(const TimelineSegment& segment, double fps) {
    if (segment.frames > 0) return segment.frames;
    PF_EXPECT_INPUT(std::isfinite(fps) && fps > 0, (Where{"", 0, "fps"}), "must be a finite rate > 0, got {}",
                    fps);
    const double n = segment.seconds * fps;
    PF_EXPECT_INPUT(std::isfinite(n) && n < static_cast<double>(INT_MAX), (Where{"", 0, "seconds"}),
                    "{} s at {} fps is not a usable number of frames", segment.seconds, fps);
    // Checked before lround, which could not hold a large negative product in an int.
    if (!(n >= 1)) return 1;
    return static_cast<int>(std::lround(n));
}

uint64_t segment_seed(const Timeline& timeline, size_t index, uint64_t fallback) {
    if (index < timeline.segments.size() && timeline.segments[index].seed)
        return *timeline.segments[index].seed;
    // Unsigned wrap-around is defined, and a fallback near 2^64 is the caller's choice.
    return timeline.seed.value_or(fallback) + index;
}

}  // namespace phasefusion::compose
