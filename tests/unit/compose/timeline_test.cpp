// Timeline files (generate --timeline): the documented example read to known values, canonical
// round trips, every refusal naming its field path, and segment lengths in frames.
#include "compose/timeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion::compose {
namespace {

constexpr const char* kSource = "walk.timeline.json";

// The example of docs/formats.md, "Timeline files".
constexpr const char* kExample = R"json(
{"fps": 30, "tempo": 1, "seed": 7, "guidance": 2.5, "blend_frames": 10,
 "segments": [
   {"text": "a person walks forward", "seconds": 4},
   {"text": "someone waves with the right arm", "frames": 60, "seed": 3, "guidance": 3.0, "blend_frames": 8},
   {"text": "a person runs", "seconds": 6, "mix": {"text": "a person raises both arms", "weight": 0.3}}
 ]}
)json";

TimelineSegment seconds_segment(std::string text, double seconds) {
    TimelineSegment s;
    s.text    = std::move(text);
    s.seconds = seconds;
    return s;
}

TimelineSegment frames_segment(std::string text, int frames) {
    TimelineSegment s;
    s.text   = std::move(text);
    s.frames = frames;
    return s;
}

// The error a refused input raised; fails the test if there was none or it was not BadInput.
Error refusal(const std::string& text) {
    try {
        parse_timeline_json(text, kSource);
    } catch (const Error& e) {
        return e;
    }
    ADD_FAILURE() << "accepted: " << text;
    return Error(ErrorKind::Internal, Where{}, "accepted");
}

void expect_refused(const std::string& text, const std::string& field, const std::string& says) {
    SCOPED_TRACE(text);
    const Error e = refusal(text);
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where().file, kSource);
    EXPECT_EQ(e.where().line, 0);
    EXPECT_EQ(e.where().field, field) << e.what();
    EXPECT_NE(e.message().find(says), std::string::npos) << e.what();
}

// A timeline of one segment whose fields are `segment` (JSON members, without braces) and with
// `top` (members, or empty) at the top level.
std::string one_segment(const std::string& segment, const std::string& top = "") {
    return "{" + top + (top.empty() ? "" : ", ") + R"("segments": [{)" + segment + "}]}";
}

// Two segments: the first a plain one, the second with `segment`'s members.
std::string second_segment(const std::string& segment) {
    return R"({"segments": [{"text": "a person walks", "seconds": 2}, {)" + segment + "}]}";
}

TEST(Timeline, DocumentedExampleReadsToItsValues) {
    const Timeline t = parse_timeline_json(kExample, kSource);
    EXPECT_EQ(t.fps, 30.0);
    EXPECT_EQ(t.tempo, 1.0);
    EXPECT_EQ(t.seed, uint64_t{7});
    EXPECT_EQ(t.guidance, 2.5);
    EXPECT_EQ(t.blend_frames, 10);
    EXPECT_FALSE(t.loop);
    EXPECT_FALSE(t.in_place);
    ASSERT_EQ(t.segments.size(), 3u);

    const TimelineSegment& walk = t.segments[0];
    EXPECT_EQ(walk.text, "a person walks forward");
    EXPECT_EQ(walk.seconds, 4.0);
    EXPECT_EQ(walk.frames, 0);
    EXPECT_FALSE(walk.seed);
    EXPECT_FALSE(walk.guidance);
    EXPECT_FALSE(walk.blend_frames);
    EXPECT_FALSE(walk.mix);

    const TimelineSegment& wave = t.segments[1];
    EXPECT_EQ(wave.text, "someone waves with the right arm");
    EXPECT_EQ(wave.seconds, 0.0);
    EXPECT_EQ(wave.frames, 60);
    EXPECT_EQ(wave.seed, uint64_t{3});
    EXPECT_EQ(wave.guidance, 3.0);
    EXPECT_EQ(wave.blend_frames, 8);
    EXPECT_FALSE(wave.mix);

    const TimelineSegment& run = t.segments[2];
    EXPECT_EQ(run.text, "a person runs");
    EXPECT_EQ(run.seconds, 6.0);
    ASSERT_TRUE(run.mix);
    EXPECT_EQ(run.mix->text, "a person raises both arms");
    EXPECT_EQ(run.mix->weight, 0.3);

    EXPECT_EQ(segment_frames(walk, *t.fps), 120);
    EXPECT_EQ(segment_frames(wave, *t.fps), 60);
    EXPECT_EQ(segment_frames(run, *t.fps), 180);
}

TEST(Timeline, OptionalFieldsStayUnsetAndMixWeightDefaultsToAHalf) {
    const Timeline t = parse_timeline_json(
        one_segment(R"("text": "a person jumps", "frames": 40, "mix": {"text": "a person spins"})"), kSource);
    EXPECT_FALSE(t.fps);
    EXPECT_FALSE(t.tempo);
    EXPECT_FALSE(t.seed);
    EXPECT_FALSE(t.guidance);
    EXPECT_FALSE(t.blend_frames);
    ASSERT_EQ(t.segments.size(), 1u);
    ASSERT_TRUE(t.segments[0].mix);
    EXPECT_EQ(t.segments[0].mix->weight, 0.5);
}

TEST(Timeline, LoopInPlaceAndBoundaryValuesAreAccepted) {
    const Timeline t = parse_timeline_json(
        one_segment(R"("text": "a person walks in a circle", "seconds": 3600, "seed": 4611686018427387904,
                       "guidance": 20, "mix": {"text": "a person limps", "weight": 1})",
                    R"("loop": true, "in_place": true, "fps": 240, "tempo": 0.5, "seed": 0, "guidance": 0,
                       "blend_frames": 200)"),
        kSource);
    EXPECT_TRUE(t.loop);
    EXPECT_TRUE(t.in_place);
    EXPECT_EQ(t.fps, 240.0);
    EXPECT_EQ(t.tempo, 0.5);
    EXPECT_EQ(t.seed, uint64_t{0});
    EXPECT_EQ(t.guidance, 0.0);
    EXPECT_EQ(t.blend_frames, 200);
    EXPECT_EQ(t.segments[0].seconds, 3600.0);
    EXPECT_EQ(t.segments[0].seed, uint64_t{1} << 62);
    EXPECT_EQ(t.segments[0].mix->weight, 1.0);
    EXPECT_EQ(segment_frames(t.segments[0], *t.fps), 864000);

    const Timeline other = parse_timeline_json(
        second_segment(R"("text": "x", "frames": 72000, "blend_frames": 0, "guidance": 0)"), kSource);
    EXPECT_EQ(other.segments[1].frames, 72000);
    EXPECT_EQ(other.segments[1].blend_frames, 0);
}

TEST(Timeline, RoundTripsThroughCanonicalJSON) {
    std::vector<Timeline> cases;

    cases.push_back(parse_timeline_json(kExample, kSource));

    Timeline minimal;
    minimal.segments.push_back(frames_segment("a person sits down", 1));
    cases.push_back(minimal);

    // Doubles with no short decimal form, extreme seeds, unicode and JSON escapes in the text.
    Timeline awkward;
    awkward.fps          = 1.0 / 3.0 * 90;
    awkward.tempo        = 0.1 * 3 + 1;
    awkward.seed         = uint64_t{1} << 62;
    awkward.guidance     = 1e-300;
    awkward.blend_frames = 0;
    awkward.segments.push_back(
        seconds_segment("une personne marche \xc3\xa0 reculons \"vite\"\\\n", 1.0 / 3.0));
    TimelineSegment second = frames_segment("\t someone waves ", 72000);
    second.seed            = 0;
    second.guidance        = 20;
    second.blend_frames    = 200;
    second.mix             = MixSpec{"a person crouches", 0.1};
    awkward.segments.push_back(second);
    TimelineSegment third = seconds_segment("a person turns left", 3600);
    third.mix             = MixSpec{"a person turns right", 0};
    awkward.segments.push_back(third);
    cases.push_back(awkward);

    Timeline loop;
    loop.loop     = true;
    loop.in_place = true;
    loop.segments.push_back(seconds_segment("a person jogs", 2.25));
    cases.push_back(loop);

    Timeline longest;
    longest.seed = 12345;
    for (int i = 0; i < kTimelineMaxSegments; ++i) {
        TimelineSegment s = i % 2 ? frames_segment("step " + std::to_string(i), i + 1)
                                  : seconds_segment("pose " + std::to_string(i), 0.05 * (i + 1));
        if (i > 0 && i % 3 == 0) s.blend_frames = i % 200;
        longest.segments.push_back(s);
    }
    cases.push_back(longest);

    for (size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(i);
        const std::string json = timeline_to_json(cases[i]);
        const Timeline back    = parse_timeline_json(json, kSource);
        EXPECT_EQ(back, cases[i]) << json;
        // Canonical: writing what was read gives the same bytes.
        EXPECT_EQ(timeline_to_json(back), json);
    }
    // The comparison itself sees a difference in any one field.
    Timeline changed                = cases[2];
    changed.segments[1].mix->weight = 0.2;
    EXPECT_NE(changed, cases[2]);
}

TEST(Timeline, CanonicalJSONLeavesOutUnsetFieldsInAFixedOrder) {
    Timeline t;
    t.guidance = 2;
    t.fps      = 20;
    t.segments.push_back(seconds_segment("a person walks", 1.5));
    const std::string json = timeline_to_json(t);
    EXPECT_EQ(json.find("tempo"), std::string::npos) << json;
    EXPECT_EQ(json.find("seed"), std::string::npos) << json;
    EXPECT_EQ(json.find("loop"), std::string::npos) << json;
    EXPECT_EQ(json.find("in_place"), std::string::npos) << json;
    EXPECT_EQ(json.find("frames"), std::string::npos) << json;
    EXPECT_EQ(json.find("mix"), std::string::npos) << json;
    ASSERT_NE(json.find("\"fps\""), std::string::npos);
    EXPECT_LT(json.find("\"fps\""), json.find("\"guidance\""));
    EXPECT_LT(json.find("\"guidance\""), json.find("\"segments\""));
    EXPECT_LT(json.find("\"text\""), json.find("\"seconds\""));
    EXPECT_EQ(json.back(), '\n');
}

TEST(Timeline, RefusesWhatIsNotOneJSONObject) {
    expect_refused("", "", "not valid JSON");
    expect_refused("{", "", "not valid JSON");
    expect_refused(R"({"segments": []} {})", "", "not valid JSON");
    expect_refused("[]", "", "expected one JSON object");
    expect_refused("\"segments\"", "", "expected one JSON object");
    // JSON has no NaN or infinity; nlohmann refuses the spellings and numbers too large for double.
    expect_refused(one_segment(R"("text": "a", "seconds": NaN)"), "", "not valid JSON");
    expect_refused(one_segment(R"("text": "a", "seconds": Infinity)"), "", "not valid JSON");
    expect_refused(one_segment(R"("text": "a", "seconds": 1e999)"), "", "not valid JSON");
    expect_refused(one_segment(R"("text": "a", "seconds": 4,)"), "", "not valid JSON");
}

TEST(Timeline, RefusesUnknownAndRepeatedKeysByPath) {
    expect_refused(one_segment(R"("text": "a", "seconds": 1)", R"("sed": 3)"), "sed",
                   "did you mean \"seed\"");
    expect_refused(one_segment(R"("text": "a", "seconds": 1)", R"("format": "x")"), "format",
                   "allowed: fps, tempo, seed");
    expect_refused(second_segment(R"("text": "a", "sconds": 1)"), "segments[1].sconds",
                   "did you mean \"seconds\"");
    expect_refused(one_segment(R"("text": "a", "seconds": 1, "mix": {"text": "b", "wieght": 0.2})"),
                   "segments[0].mix.wieght", "did you mean \"weight\"");
    expect_refused(one_segment(R"("text": "a", "seconds": 1)", R"("fps": 20, "fps": 30)"), "fps",
                   "repeated key");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "seconds": 2)"), "segments[1].seconds",
                   "repeated key");
    expect_refused(one_segment(R"("text": "a", "seconds": 1, "mix": {"text": "b", "text": "c"})"),
                   "segments[0].mix.text", "repeated key");
}

TEST(Timeline, RefusesBadTopLevelValues) {
    const std::string seg = R"("text": "a person walks", "seconds": 2)";
    expect_refused(one_segment(seg, R"("fps": "30")"), "fps", "must be a number in [1, 240]");
    expect_refused(one_segment(seg, R"("fps": 0)"), "fps", "[1, 240]");
    expect_refused(one_segment(seg, R"("fps": 240.5)"), "fps", "[1, 240]");
    expect_refused(one_segment(seg, R"("fps": -20)"), "fps", "[1, 240]");
    expect_refused(one_segment(seg, R"("fps": null)"), "fps", "must be a number");
    expect_refused(one_segment(seg, R"("tempo": 0.49)"), "tempo", "[0.5, 2]");
    expect_refused(one_segment(seg, R"("tempo": 2.01)"), "tempo", "[0.5, 2]");
    expect_refused(one_segment(seg, R"("seed": -1)"), "seed", "JSON integer in [0, 2^62]");
    expect_refused(one_segment(seg, R"("seed": 7.0)"), "seed", "JSON integer");
    expect_refused(one_segment(seg, R"("seed": 1e3)"), "seed", "JSON integer");
    expect_refused(one_segment(seg, R"("seed": "7")"), "seed", "JSON integer");
    expect_refused(one_segment(seg, R"("seed": 4611686018427387905)"), "seed", "[0, 2^62]");
    expect_refused(one_segment(seg, R"("seed": 18446744073709551616)"), "seed", "JSON integer");
    expect_refused(one_segment(seg, R"("guidance": 20.001)"), "guidance", "[0, 20]");
    expect_refused(one_segment(seg, R"("guidance": -0.5)"), "guidance", "[0, 20]");
    expect_refused(one_segment(seg, R"("blend_frames": 8.5)"), "blend_frames", "JSON integer in [0, 200]");
    expect_refused(one_segment(seg, R"("blend_frames": 10.0)"), "blend_frames", "JSON integer");
    expect_refused(one_segment(seg, R"("blend_frames": 201)"), "blend_frames", "[0, 200]");
    expect_refused(one_segment(seg, R"("blend_frames": -1)"), "blend_frames", "[0, 200]");
    expect_refused(one_segment(seg, R"("blend_frames": 3000000000)"), "blend_frames", "[0, 200]");
    expect_refused(one_segment(seg, R"("loop": "yes")"), "loop", "true or false");
    expect_refused(one_segment(seg, R"("loop": 1)"), "loop", "true or false");
    expect_refused(one_segment(seg, R"("in_place": true)"), "in_place", "only with \"loop\": true");
    expect_refused(one_segment(seg, R"("loop": false, "in_place": true)"), "in_place", "only with");
    expect_refused(
        R"({"loop": true, "segments": [{"text": "a", "seconds": 1}, {"text": "b", "seconds": 1}]})", "loop",
        "repeats one segment");
}

TEST(Timeline, RefusesMissingEmptyOrOverlongSegmentLists) {
    expect_refused(R"({"fps": 20})", "segments", "missing");
    expect_refused(R"({"segments": {"text": "a", "seconds": 1}})", "segments", "must be an array");
    expect_refused(R"({"segments": []})", "segments", "at least one segment");
    expect_refused(R"({"segments": ["a person walks"]})", "segments[0]", "must be an object");

    std::string many = R"({"segments": [)";
    for (int i = 0; i <= kTimelineMaxSegments; ++i)
        many += (i ? "," : "") + std::string(R"({"text": "a", "frames": 1})");
    many += "]}";
    expect_refused(many, "segments", "at most 256 segments, got 257");
}

TEST(Timeline, RefusesBadSegmentText) {
    expect_refused(R"({"segments": [{"seconds": 1}]})", "segments[0].text", "missing");
    expect_refused(one_segment(R"("text": "", "seconds": 1)"), "segments[0].text", "non-empty");
    expect_refused(second_segment(R"("text": " \t\n ", "seconds": 1)"), "segments[1].text", "non-empty");
    expect_refused(one_segment(R"("text": 5, "seconds": 1)"), "segments[0].text", "must be a string");
    expect_refused(one_segment(R"("text": ["a"], "seconds": 1)"), "segments[0].text", "must be a string");
}

TEST(Timeline, RefusesBadSegmentLengths) {
    expect_refused(one_segment(R"("text": "a", "seconds": 0)"), "segments[0].seconds", "(0, 3600]");
    expect_refused(one_segment(R"("text": "a", "seconds": -2)"), "segments[0].seconds", "(0, 3600]");
    expect_refused(one_segment(R"("text": "a", "seconds": 3600.5)"), "segments[0].seconds", "(0, 3600]");
    expect_refused(one_segment(R"("text": "a", "seconds": "4")"), "segments[0].seconds", "must be a number");
    expect_refused(one_segment(R"("text": "a", "seconds": true)"), "segments[0].seconds", "must be a number");
    expect_refused(second_segment(R"("text": "a", "frames": 0)"), "segments[1].frames", "[1, 72000]");
    expect_refused(second_segment(R"("text": "a", "frames": -5)"), "segments[1].frames", "[1, 72000]");
    expect_refused(second_segment(R"("text": "a", "frames": 72001)"), "segments[1].frames", "[1, 72000]");
    expect_refused(second_segment(R"("text": "a", "frames": 60.5)"), "segments[1].frames", "JSON integer");
    expect_refused(second_segment(R"("text": "a", "frames": 60.0)"), "segments[1].frames", "JSON integer");
    expect_refused(second_segment(R"("text": "a", "frames": 2147483648)"), "segments[1].frames",
                   "JSON integer");
    expect_refused(second_segment(R"("text": "a", "seconds": 2, "frames": 40)"), "segments[1]", "both");
    expect_refused(second_segment(R"("text": "a")"), "segments[1]", "exactly one of \"seconds\"");
    // 0 means "unset" in the struct: an explicit 0 must not pass as the absent half of the pair.
    expect_refused(second_segment(R"("text": "a", "seconds": 0, "frames": 40)"), "segments[1].seconds",
                   "(0, 3600]");
    expect_refused(second_segment(R"("text": "a", "seconds": 2, "frames": 0)"), "segments[1].frames",
                   "[1, 72000]");
}

TEST(Timeline, RefusesBadSegmentSettings) {
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "seed": -3)"), "segments[1].seed",
                   "[0, 2^62]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "seed": 4611686018427387905)"),
                   "segments[1].seed", "[0, 2^62]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "guidance": 21)"), "segments[1].guidance",
                   "[0, 20]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "guidance": "3")"), "segments[1].guidance",
                   "must be a number");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "blend_frames": 201)"),
                   "segments[1].blend_frames", "[0, 200]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "blend_frames": 4.5)"),
                   "segments[1].blend_frames", "JSON integer");
    expect_refused(one_segment(R"("text": "a", "seconds": 1, "blend_frames": 8)"), "segments[0].blend_frames",
                   "first segment has no join");
    // Even 0 on segment 0: it would say something about a join that does not exist.
    expect_refused(one_segment(R"("text": "a", "seconds": 1, "blend_frames": 0)", R"("loop": true)"),
                   "segments[0].blend_frames", "first segment");
}

TEST(Timeline, RefusesBadMixes) {
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": "b")"), "segments[1].mix",
                   "must be an object");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": {"weight": 0.5})"),
                   "segments[1].mix.text", "missing");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": {"text": "  "})"),
                   "segments[1].mix.text", "non-empty");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": {"text": "b", "weight": 1.5})"),
                   "segments[1].mix.weight", "[0, 1]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": {"text": "b", "weight": -0.1})"),
                   "segments[1].mix.weight", "[0, 1]");
    expect_refused(second_segment(R"("text": "a", "seconds": 1, "mix": {"text": "b", "weight": "0.3"})"),
                   "segments[1].mix.weight", "must be a number");
}

// Timelines built in code (from flags) meet the checks the parser makes, NaN included, which no
// JSON text can carry.
TEST(Timeline, ValidateRefusesTimelinesBuiltInCode) {
    auto expect_invalid = [](const Timeline& t, const std::string& field) {
        try {
            validate_timeline(t, "flags");
            ADD_FAILURE() << "accepted, expected an error at " << field;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput);
            EXPECT_EQ(e.where().file, "flags");
            EXPECT_EQ(e.where().field, field) << e.what();
        }
        EXPECT_THROW(timeline_to_json(t), Error) << field;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Timeline good;
    good.segments.push_back(seconds_segment("a person walks", 2));
    good.segments.push_back(frames_segment("a person stops", 20));
    EXPECT_NO_THROW(validate_timeline(good, "flags"));

    expect_invalid(Timeline{}, "segments");
    Timeline t = good;
    t.fps      = nan;
    expect_invalid(t, "fps");
    t       = good;
    t.tempo = std::numeric_limits<double>::infinity();
    expect_invalid(t, "tempo");
    t      = good;
    t.seed = kTimelineMaxSeed + 1;
    expect_invalid(t, "seed");
    t                     = good;
    t.segments[0].seconds = nan;
    expect_invalid(t, "segments[0].seconds");
    t                     = good;
    t.segments[1].seconds = 1;
    expect_invalid(t, "segments[1]");
    t                    = good;
    t.segments[1].frames = 0;
    expect_invalid(t, "segments[1]");
    t                  = good;
    t.segments[1].text = "caf\xe9";  // Latin-1, as a shell in another locale may pass it
    expect_invalid(t, "segments[1].text");
    t                 = good;
    t.segments[1].mix = MixSpec{"a person hops", nan};
    expect_invalid(t, "segments[1].mix.weight");
    t                          = good;
    t.segments[0].blend_frames = 5;
    expect_invalid(t, "segments[0].blend_frames");
    t          = good;
    t.in_place = true;
    expect_invalid(t, "in_place");
}

TEST(Timeline, ReadsAFileAndNamesItInErrors) {
    test::TempDir dir;
    const auto good = dir / "good.json";
    std::ofstream(good) << kExample;
    EXPECT_EQ(read_timeline_file(good), parse_timeline_json(kExample, kSource));

    const auto bad = dir / "bad.json";
    std::ofstream(bad) << one_segment(R"("text": "a", "seconds": 0)");
    try {
        read_timeline_file(bad);
        ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.where().file, bad.string());
        EXPECT_EQ(e.where().field, "segments[0].seconds");
    }

    for (const auto& unreadable : {dir / "missing.json", dir.path()}) {
        SCOPED_TRACE(unreadable.string());
        try {
            read_timeline_file(unreadable);
            ADD_FAILURE() << "accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput);
            EXPECT_EQ(e.where().file, unreadable.string());
            EXPECT_NE(std::string(e.what()).find(unreadable.string()), std::string::npos) << e.what();
        }
    }
}

TEST(Timeline, SegmentFramesRoundsSecondsAtTheRate) {
    EXPECT_EQ(segment_frames(frames_segment("a", 60), 30), 60);
    EXPECT_EQ(segment_frames(frames_segment("a", 60), 240), 60);
    EXPECT_EQ(segment_frames(seconds_segment("a", 4), 30), 120);
    EXPECT_EQ(segment_frames(seconds_segment("a", 4), 20), 80);
    // Halves round away from zero (lround), not to even: 1.5 -> 2 and 2.5 -> 3.
    EXPECT_EQ(segment_frames(seconds_segment("a", 0.375), 4), 2);
    EXPECT_EQ(segment_frames(seconds_segment("a", 0.625), 4), 3);
    EXPECT_EQ(segment_frames(seconds_segment("a", 0.6), 4), 2);   // 2.4
    EXPECT_EQ(segment_frames(seconds_segment("a", 0.65), 4), 3);  // 2.6
    EXPECT_EQ(segment_frames(seconds_segment("a", 1.0 / 3.0), 30), 10);
    EXPECT_EQ(segment_frames(seconds_segment("a", 9.8), 20), 196);  // HumanML3D's longest clip
    // Never shorter than one frame.
    EXPECT_EQ(segment_frames(seconds_segment("a", 0.01), 20), 1);
    EXPECT_EQ(segment_frames(seconds_segment("a", 1e-9), 1), 1);
    EXPECT_EQ(segment_frames(seconds_segment("a", 3600), 240), 864000);
    EXPECT_EQ(segment_frames(seconds_segment("a", 2.5), 29.97), 75);  // 74.925

    EXPECT_THROW(segment_frames(seconds_segment("a", 1), 0), Error);
    EXPECT_THROW(segment_frames(seconds_segment("a", 1), std::numeric_limits<double>::quiet_NaN()), Error);
    EXPECT_THROW(segment_frames(seconds_segment("a", 1e300), 240), Error);
}

TEST(Timeline, SegmentSeedPrefersTheSegmentThenTheTimelineThenTheFallback) {
    Timeline t = parse_timeline_json(kExample, kSource);  // seed 7; segment 1 has seed 3
    EXPECT_EQ(segment_seed(t, 0, 99), 7u);
    EXPECT_EQ(segment_seed(t, 1, 99), 3u);
    EXPECT_EQ(segment_seed(t, 2, 99), 9u);
    t.seed.reset();
    EXPECT_EQ(segment_seed(t, 0, 99), 99u);
    EXPECT_EQ(segment_seed(t, 1, 99), 3u);
    EXPECT_EQ(segment_seed(t, 2, 99), 101u);
}

TEST(Timeline, PathArriveAndKeyframesReadToTheirValuesAndRoundTrip) {
    std::string joints = "[";
    for (int j = 0; j < 22; ++j)
        joints += std::string(j ? "," : "") + "[0.5, " + std::to_string(j * 0.1) + ", -1]";
    joints += "]";
    const Timeline t = parse_timeline_json(
        one_segment(
            R"("text": "a person walks", "seconds": 2)",
            R"("path": {"points": [[0, 0], [0, 4], [4, 4.5]], "times": [0, 3, 7.5]}, "keyframes": [{"frame": 12, "joints": )" +
                joints + "}]"),
        kSource);
    ASSERT_TRUE(t.path);
    ASSERT_EQ(t.path->points.size(), 3u);
    EXPECT_EQ(t.path->points[2][0], 4);
    EXPECT_EQ(t.path->points[2][1], 4.5);
    EXPECT_EQ(t.path->times, (std::vector<double>{0, 3, 7.5}));
    ASSERT_EQ(t.keyframes.size(), 1u);
    EXPECT_EQ(t.keyframes[0].frame, 12);
    ASSERT_EQ(t.keyframes[0].joints.size(), 66u);
    EXPECT_DOUBLE_EQ(t.keyframes[0].joints[3 * 21 + 1], 21 * 0.1);
    EXPECT_EQ(parse_timeline_json(timeline_to_json(t), kSource), t);

    const Timeline a = parse_timeline_json(one_segment(R"("text": "a person walks", "seconds": 2)",
                                                       R"("arrive": {"x": 3, "z": -2, "heading": 90})"),
                                           kSource);
    ASSERT_TRUE(a.arrive);
    EXPECT_EQ(a.arrive->x, 3);
    EXPECT_EQ(a.arrive->z, -2);
    EXPECT_EQ(a.arrive->heading, 90);
    EXPECT_EQ(parse_timeline_json(timeline_to_json(a), kSource), a);
}

TEST(Timeline, RefusesBadPathsArrivalsAndKeyframesByField) {
    const std::string seg = R"("text": "a person walks", "seconds": 2)";
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0]]})"), "path.points", "2 to 10000 points");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1]]})"), "path.points[1]", "[x, z]");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0], [1, 0]]})"), "path.points[2]",
                   "must differ");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0]], "times": [1, 2]})"),
                   "path.times[0]", "must be 0");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0], [2, 0]], "times": [0, 2, 2]})"),
                   "path.times[2]", "later than");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0]], "times": [0]})"), "path.times",
                   "one time per point");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0]], "speed": 1})"), "path.speed",
                   "unknown key");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0]]}, "loop": true)"), "path",
                   "cannot be combined");
    expect_refused(one_segment(seg, R"("path": {"points": [[0, 0], [1, 0]]}, "arrive": {"x": 1, "z": 2})"),
                   "arrive", "not both");
    expect_refused(one_segment(seg, R"("arrive": {"x": 1})"), "arrive.z", "missing");
    expect_refused(one_segment(seg, R"("keyframes": [{"frame": 3, "joints": [[0, 0, 0]]}])"),
                   "keyframes[0].joints", "22 joints");
    expect_refused(one_segment(seg, R"("keyframes": [{"frame": 1.5, "joints": []}])"), "keyframes[0].frame",
                   "integer");
}

}  // namespace
}  // namespace phasefusion::compose
