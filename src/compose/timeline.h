#pragma once

// A timeline: the prompts of one `generate --timeline` run, in order, each with its length and
// optional per-segment sampling settings, and the JSON file that holds it (docs/formats.md,
// "Timeline files"). Plain data, torch-free; the pipeline in model/ turns it into motion.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace phasefusion::compose {

// The allowed ranges, shared by the parser, validate_timeline and the CLI flags that set the same
// settings, so that a file and a flag accept the same values.
inline constexpr int kTimelineMaxSegments    = 256;
inline constexpr double kTimelineMaxSeconds  = 3600;   // one segment
inline constexpr int kTimelineMaxFrames      = 72000;  // one segment: an hour at 20 fps
inline constexpr double kTimelineMinFps      = 1;
inline constexpr double kTimelineMaxFps      = 240;
inline constexpr double kTimelineMinTempo    = 0.5;
inline constexpr double kTimelineMaxTempo    = 2;
inline constexpr double kTimelineMaxGuidance = 20;
inline constexpr int kTimelineMaxBlendFrames = 200;
inline constexpr uint64_t kTimelineMaxSeed   = uint64_t{1} << 62;

// A second prompt whose conditioning is blended into a segment's: weight 0 is the segment's own
// text only, 1 this text only.
struct MixSpec {
    std::string text;     // non-empty after trimming
    double weight = 0.5;  // [0, 1]

    bool operator==(const MixSpec&) const = default;
};

// A path on the floor for the take to follow (docs/control.md): points [x, z] in metres, and
// optionally the time (seconds from the take's start) at which the figure is at each point.
inline constexpr int kTimelineMaxPathPoints    = 10000;
inline constexpr double kTimelineMaxCoordinate = 10000;  // metres from the origin
inline constexpr int kTimelineMaxKeyframes     = 64;
inline constexpr int kKeyPoseJoints            = 22;

struct PathSpec {
    std::vector<std::array<double, 2>> points;  // [2, 10000] points
    std::vector<double> times;                  // empty, or one per point: 0, then increasing

    bool operator==(const PathSpec&) const = default;
};

// Where the take ends: the root over (x, z), facing `heading` (degrees about Y, 0 faces +Z and 90
// faces +X) if given.
struct ArriveSpec {
    double x = 0, z = 0;
    std::optional<double> heading;

    bool operator==(const ArriveSpec&) const = default;
};

// A full-body pose met at an output frame; its root position and heading come from the take.
struct KeyframeSpec {
    int frame = 0;
    std::vector<double> joints;  // [22 * 3] metres, Y up

    bool operator==(const KeyframeSpec&) const = default;
};

struct TimelineSegment {
    std::string text;  // non-empty after trimming; kept as written
    // The length: exactly one of the two is set (> 0); the other stays 0.
    double seconds = 0;               // (0, 3600]
    int frames     = 0;               // [1, 72000], at the timeline's fps
    std::optional<uint64_t> seed;     // [0, 2^62]; default: the timeline's seed + segment index
    std::optional<double> guidance;   // [0, 20]
    std::optional<int> blend_frames;  // [0, 200]: the join INTO this segment; an error on segment 0
    std::optional<MixSpec> mix;       // blend this segment's prompt with another

    bool operator==(const TimelineSegment&) const = default;
};

// Unset optionals mean "what the command line or the model says".
struct Timeline {
    std::vector<TimelineSegment> segments;  // at least 1, at most 256
    std::optional<double> fps;              // [1, 240]
    std::optional<double> tempo;            // [0.5, 2]
    std::optional<uint64_t> seed;           // [0, 2^62]
    std::optional<double> guidance;         // [0, 20]
    std::optional<int> blend_frames;        // [0, 200], default for every join
    bool loop     = false;                  // only with exactly one segment
    bool in_place = false;                  // only with loop
    bool cleanup  = true;                   // false: no clean-up stage (rig/motion_cleanup.h)
    std::optional<PathSpec> path;           // not with loop or arrive
    std::optional<ArriveSpec> arrive;       // not with loop
    std::vector<KeyframeSpec> keyframes;    // at most 64

    bool operator==(const Timeline&) const = default;
};

// Strict: the text must be one JSON object; every field its JSON type (integers as integer
// literals); unknown and repeated keys are errors. Each error is BadInput with
// Where{source, 0, "segments[1].seconds"}-style field paths and a message saying what is wrong and
// what is allowed.
Timeline parse_timeline_json(const std::string& text, const std::string& source);
// A path file (`generate --path FILE.json`): {"points": [[x, z], ...], "times": [...]}, as strict as
// a timeline; errors name `source` and the field ("points[3]").
PathSpec parse_path_json(const std::string& text, const std::string& source);
PathSpec read_path_file(const std::filesystem::path& path);

// BadInput naming the path if it cannot be read or is a folder.
Timeline read_timeline_file(const std::filesystem::path& path);
// Canonical: fixed key order, unset optionals and false flags left out, numbers written so that
// they read back to the same double; parse(to_json(t)) == t for every valid t. BadInput for a
// timeline validate_timeline refuses.
std::string timeline_to_json(const Timeline& timeline);

// The checks parse_timeline_json makes on the values, for timelines built in code (from CLI
// flags); BadInput with the same field paths, under `source`. A length field that is 0 counts as
// unset.
void validate_timeline(const Timeline& timeline, const std::string& source = "");

// The part of validate_timeline that checks the path, arrival and keyframes and how they combine
// with a loop (for a timeline whose segments come from CLI flags).
void validate_control(const Timeline& timeline, const std::string& source = "");

// A segment's length in frames at `fps`: frames, or max(1, lround(seconds * fps)). BadInput for
// an fps that is not finite and > 0, or a length that does not fit an int.
int segment_frames(const TimelineSegment& segment, double fps);

// The seed segment `index` samples with: its own, else (the timeline's seed, else `fallback`) +
// index, so that segments differ and one segment's seed does not shift the others.
uint64_t segment_seed(const Timeline& timeline, size_t index, uint64_t fallback);

}  // namespace phasefusion::compose
