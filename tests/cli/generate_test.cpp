// generate, pack-model and info on a model file, end to end on a tiny model trained in the test
// (word vectors from a fixture file, timing head, mirrored clips): outputs by extension with their
// provenance, the same seed giving the same bytes, a packed fp32 file giving exactly what its
// training folder gives, fp16 within a stated tolerance, and clean failures.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "generation_fixture.h"
#include "io/bundle_file.h"
#include "io/npy.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Generate : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_   = new TempDir();
        model_ = diffusion_model_dir(*dir_, "m");
        auto t = run(train_diffusion_args(model_, tiny_generation_config(*dir_)), 300);
        ASSERT_EQ(t.exit_code, 0) << t.describe();
        for (const auto& [name, extra] : {std::pair<std::string, std::string>{"m16.pfb", ""},
                                          {"m32.pfb", "--fp32"},
                                          {"ext.pfb", "--word-vectors"}}) {
            std::vector<std::string> a = {"pack-model",
                                          "--model-dir",
                                          model_.string(),
                                          "--data",
                                          tiny_dataset().string(),
                                          "--out",
                                          (*dir_ / name).string(),
                                          "--name",
                                          "tiny",
                                          "--licence",
                                          "CC BY-NC 4.0 (test)"};
            if (!extra.empty()) a.push_back(extra);
            if (extra == "--word-vectors")
                a.insert(a.end(), {(*dir_ / "vectors.json").string(), "--extra-words", "10",
                                   "--extra-min-cosine", "0.99"});
            auto p = run(a, 120);
            ASSERT_EQ(p.exit_code, 0) << p.describe();
        }
    }
    static void TearDownTestSuite() { delete dir_; }

    static RunResult generate(const std::vector<std::string>& extra,
                              const fs::path& model = *dir_ / "m16.pfb") {
        std::vector<std::string> a = {"generate", "a person walks", "--model", model.string(), "--steps",
                                      "4",        "--threads",      "1",       "--no-progress"};
        a.insert(a.end(), extra.begin(), extra.end());
        return run(a, 120);
    }
    static fs::path out(const std::string& name) { return *dir_ / "out" / name; }

    static TempDir* dir_;
    static fs::path model_;
};
TempDir* Generate::dir_ = nullptr;
fs::path Generate::model_;

TEST_F(Generate, WritesEachFormatWithProvenance) {
    fs::create_directories(*dir_ / "out");
    auto b = generate({"--frames", "45", "--seed", "3", "-o", out("w.bvh").string()});
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    const std::string bvh = read_file(out("w.bvh"));
    EXPECT_EQ(bvh.rfind("HIERARCHY", 0), 0u);
    EXPECT_NE(bvh.find("Frames: 45"), std::string::npos);
    EXPECT_NE(bvh.find("Frame Time: 0.05"), std::string::npos);
    auto side = json::parse(read_file(out("w.bvh.json")));
    EXPECT_EQ(side["request"]["text"], "a person walks");
    EXPECT_EQ(side["request"]["seed"].get<int>(), 3);
    EXPECT_EQ(side["request"]["frames"].get<int>(), 45);
    EXPECT_EQ(side["model"]["name"], "tiny");
    EXPECT_EQ(side["model"]["sha256"].get<std::string>().size(), 64u);
    EXPECT_FALSE(side["program"]["version"].get<std::string>().empty());
    EXPECT_GE(side["timing"]["predicted"]["period"].get<double>(), 1.0);

    auto n = generate({"--seconds", "2", "-o", out("w.npy").string(), "--joints", out("j.npy").string()});
    ASSERT_EQ(n.exit_code, 0) << n.describe();
    EXPECT_EQ(io::read_npy(out("w.npy")).shape, (std::vector<size_t>{40, 263}));
    EXPECT_EQ(io::read_npy(out("j.npy")).shape, (std::vector<size_t>{40, 22, 3}));
    EXPECT_TRUE(fs::exists(out("w.npy.json")));

    auto j = generate({"--frames", "1", "-o", out("one.json").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto m = json::parse(read_file(out("one.json")));
    EXPECT_EQ(m["format"], "phasefusion-motion");
    EXPECT_EQ(m["n_frames"].get<int>(), 1);
    EXPECT_EQ(m["joints"].size(), 1u);
    EXPECT_EQ(m["joints"][0].size(), 22u);
    EXPECT_EQ(m["skeleton"]["parents"].size(), 22u);
    EXPECT_EQ(m["segments"][0]["text"], "a person walks");
    EXPECT_EQ(m["provenance"]["model"]["name"], "tiny");
}

TEST_F(Generate, SameSeedSameBytesAndSamplesAreTheFollowingSeeds) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(generate({"--frames", "30", "--seed", "5", "-o", out("a.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "--seed", "5", "-o", out("b.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "--seed", "6", "-o", out("c.bvh").string()}).exit_code, 0);
    EXPECT_EQ(read_file(out("a.bvh")), read_file(out("b.bvh")));
    EXPECT_NE(read_file(out("a.bvh")), read_file(out("c.bvh")));
    auto s = generate({"--frames", "30", "--seed", "5", "--samples", "2", "-o", out("s.bvh").string()});
    ASSERT_EQ(s.exit_code, 0) << s.describe();
    EXPECT_EQ(read_file(out("s.1.bvh")), read_file(out("a.bvh")));
    EXPECT_EQ(read_file(out("s.2.bvh")), read_file(out("c.bvh")));
    EXPECT_FALSE(fs::exists(out("s.bvh")));
}

TEST_F(Generate, PackedFp32IsTheTrainingFolderAndFp16StaysClose) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(
        generate({"--frames", "60", "-o", out("dir.npy").string(), "--joints", out("dir_j.npy").string()},
                 model_)
            .exit_code,
        0);
    ASSERT_EQ(
        generate({"--frames", "60", "-o", out("p32.npy").string(), "--joints", out("p32_j.npy").string()},
                 *dir_ / "m32.pfb")
            .exit_code,
        0);
    ASSERT_EQ(
        generate({"--frames", "60", "-o", out("p16.npy").string(), "--joints", out("p16_j.npy").string()},
                 *dir_ / "m16.pfb")
            .exit_code,
        0);
    // Same weights, same computation: bit for bit.
    EXPECT_EQ(read_file(out("dir.npy")), read_file(out("p32.npy")));
    // Half-precision weights: joints within 2 cm of the float32 model's (a tiny random-ish model
    // amplifies weight rounding more than the default model, whose difference docs/ report).
    auto a = io::read_npy(out("p32_j.npy")), b = io::read_npy(out("p16_j.npy"));
    ASSERT_EQ(a.shape, b.shape);
    double worst = 0;
    for (size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
    EXPECT_LT(worst, 0.02);
    EXPECT_LT(fs::file_size(*dir_ / "m16.pfb"), fs::file_size(*dir_ / "m32.pfb"));
}

TEST_F(Generate, InfoPrintsLicenceVocabularyAndCaptions) {
    auto h = run({"info", (*dir_ / "m16.pfb").string()});
    ASSERT_EQ(h.exit_code, 0) << h.describe();
    EXPECT_NE(h.out.find("CC BY-NC 4.0 (test)"), std::string::npos) << h.out;
    auto j = run({"info", "--json", (*dir_ / "m16.pfb").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto doc = json::parse(j.out);
    EXPECT_EQ(doc["kind"], "model");
    EXPECT_EQ(doc["licence"], "CC BY-NC 4.0 (test)");
    EXPECT_FALSE(doc["captions"].empty());
    const auto& v = doc["vocabulary"];
    // Caption words plus the 3 most frequent vector words (text_vocab_top) beyond them.
    EXPECT_NE(std::find(v.begin(), v.end(), "walks"), v.end());
    EXPECT_NE(std::find(v.begin(), v.end(), "a"), v.end());
    EXPECT_EQ(std::find(v.begin(), v.end(), "ambles"), v.end()) << "beyond text_vocab_top, in no caption";
}

// Words appended after training read through the same frozen vectors and projection: "ambles"
// (cosine 0.9987 to "walks" in the fixture, the only word that close to a caption word) joins, and
// a prompt of known words generates exactly what the unextended model generates.
TEST_F(Generate, VocabularyExtensionAddsNearWordsAndChangesNothingElse) {
    fs::create_directories(*dir_ / "out");
    auto j = run({"info", "--json", (*dir_ / "ext.pfb").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto ext  = json::parse(j.out)["vocabulary"];
    auto base = json::parse(run({"info", "--json", (*dir_ / "m16.pfb").string()}).out)["vocabulary"];
    ASSERT_EQ(ext.size(), base.size() + 1);
    EXPECT_EQ(ext.back(), "ambles");
    ASSERT_EQ(generate({"--frames", "30", "-o", out("base.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "-o", out("ext.bvh").string()}, *dir_ / "ext.pfb").exit_code, 0);
    EXPECT_EQ(read_file(out("base.bvh")), read_file(out("ext.bvh")));
    auto r = run({"generate", "a person ambles", "--model", (*dir_ / "ext.pfb").string(), "--steps", "2",
                  "--frames", "5", "--no-progress", "-o", out("amble.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.err.find("does not know"), std::string::npos) << r.err;
}

TEST_F(Generate, UnknownWordsAreNamedOnStderr) {
    fs::create_directories(*dir_ / "out");
    auto r = run({"generate", "a person zorbles", "--model", (*dir_ / "m16.pfb").string(), "--steps", "2",
                  "--frames", "5", "--no-progress", "-o", out("u.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.err.find("zorbles"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("person,"), std::string::npos) << "known words are not listed: " << r.err;
}

TEST_F(Generate, BadRequestsExitTwoAndWriteNothing) {
    fs::create_directories(*dir_ / "bad");
    const auto bad = *dir_ / "bad";
    EXPECT_TRUE(is_input_error(generate({"-o", (bad / "x.mp4").string()}), {"x.mp4", ".bvh"}));
    EXPECT_EQ(generate({"--seconds", "0", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_EQ(generate({"--frames", "0", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_EQ(generate({"--frames", "10", "--seconds", "1", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_TRUE(
        is_input_error(generate({"-o", (bad / "x.bvh").string()}, bad / "missing.pfb"), {"missing.pfb"}));
    // A model file of another format version: the field is named.
    {
        io::BundleReader r    = io::BundleReader::open(*dir_ / "m32.pfb");
        json doc              = json::parse(r.json());
        doc["format_version"] = 99;
        io::BundleWriter w;
        w.set_json(doc.dump());
        for (const auto& name : r.names()) {
            auto t = r.tensor(name);
            w.add(name, t.dtype, t.shape, t.data.data(), t.data.size());
        }
        w.write(bad / "v99.pfb");
    }
    auto v = generate({"-o", (bad / "x.bvh").string()}, bad / "v99.pfb");
    EXPECT_TRUE(is_input_error(v, {"v99.pfb", "format_version", "99"}));
    EXPECT_TRUE(wrote_nothing(bad / "x.bvh", bad, 1)) << listing(bad);
}

// Composition (issue 17) on the tiny model: what the contract promises, independent of how good the
// tiny model's motion is.
io::NpyArray npy(const fs::path& p) {
    return io::read_npy(p);
}

double value_at(const io::NpyArray& a, size_t frame, size_t col) {
    return a.values[frame * a.shape[1] + col];
}

TEST_F(Generate, ThenSegmentsFollowEachOtherInOneClip) {
    fs::create_directories(*dir_ / "out");
    auto r =
        generate({"--frames", "30", "--then", "a person runs", "--frames", "25", "--then", "the person walks",
                  "--seconds", "1", "-o", out("t.json").string(), "--joints", out("t_j.npy").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto m = json::parse(read_file(out("t.json")));
    EXPECT_EQ(m["n_frames"].get<int>(), 75);
    ASSERT_EQ(m["segments"].size(), 3u);
    EXPECT_EQ(m["segments"][1]["text"], "a person runs");
    EXPECT_EQ(m["segments"][1]["start_frame"].get<int>(), 30);
    EXPECT_EQ(m["segments"][2]["start_frame"].get<int>(), 55);
    EXPECT_EQ(m["segments"][2]["end_frame"].get<int>(), 75);
    // The default window (30 frames) shrinks to fit the segments beside the join.
    EXPECT_EQ(m["segments"][1]["blend_frames"].get<int>(), 25);
    EXPECT_EQ(m["segments"][2]["blend_frames"].get<int>(), 20);
    // Segment i is sampled from seed + i.
    EXPECT_EQ(m["provenance"]["request"]["segments"][2]["seed"].get<int>(), 2);
    // The root is integrated over the whole clip: its step across a join is an ordinary step.
    const auto j   = npy(out("t_j.npy"));
    auto root_step = [&](size_t t) {
        const size_t a = t * 66, b = (t - 1) * 66;
        return std::hypot(j.values[a] - j.values[b], j.values[a + 2] - j.values[b + 2]);
    };
    double max_step = 0;
    for (size_t t = 1; t < 75; ++t) max_step = std::max(max_step, root_step(t));
    for (size_t join : {30u, 55u}) EXPECT_LE(root_step(join), max_step);
}

TEST_F(Generate, TimelineFileIsTheSameAsTheFlags) {
    fs::create_directories(*dir_ / "out");
    auto a = generate({"--frames", "20", "--then", "a person runs", "--frames", "24", "--seed", "4", "-o",
                       out("flags.npy").string()});
    ASSERT_EQ(a.exit_code, 0) << a.describe();
    write_file_atomic(out("take.json"), R"({"seed": 4, "segments": [{"text": "a person walks", "frames": 20},
        {"text": "a person runs", "frames": 24}]})");
    auto b =
        run({"generate", "--timeline", out("take.json").string(), "--model", (*dir_ / "m16.pfb").string(),
             "--steps", "4", "--threads", "1", "--no-progress", "-o", out("file.npy").string()},
            120);
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    EXPECT_EQ(read_file(out("flags.npy")), read_file(out("file.npy")));
    // A bad field is named with its path.
    write_file_atomic(out("bad_take.json"), R"({"segments": [{"text": "a person walks", "secs": 2}]})");
    auto c = run({"generate", "--timeline", out("bad_take.json").string(), "--model",
                  (*dir_ / "m16.pfb").string(), "-o", out("never.bvh").string()},
                 60);
    EXPECT_TRUE(is_input_error(c, {"bad_take.json", "segments[0].secs"}));
    EXPECT_FALSE(fs::exists(out("never.bvh")));
}

// 60 fps reads the same phase signal between the 20 fps frames: at shared instants the pose columns
// agree and the per-frame increments are a third; tempo 2 at 40 fps is tempo 1 at 20 fps, frame for
// frame; tempo 1 is no tempo at all.
TEST_F(Generate, FpsAndTempoReadTheSignalAtOtherTimes) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(generate({"--frames", "30", "-o", out("f20.npy").string()}).exit_code, 0);
    auto r = generate({"--frames", "90", "--fps", "60", "-o", out("f60.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const std::string bvh = read_file(out("f60.bvh"));
    EXPECT_NE(bvh.find("Frames: 90"), std::string::npos);
    EXPECT_NE(bvh.find("Frame Time: 0.01666666"), std::string::npos) << bvh.substr(bvh.find("Frames:"), 40);
    ASSERT_EQ(generate({"--frames", "90", "--fps", "60", "-o", out("f60.npy").string()}).exit_code, 0);
    const auto a = npy(out("f20.npy")), b = npy(out("f60.npy"));
    ASSERT_EQ(b.shape, (std::vector<size_t>{90, 263}));
    double max_pose = 0, max_inc = 0;
    for (size_t t = 0; t < 30; ++t)
        for (size_t c = 0; c < 263; ++c) {
            const bool inc = c < 3 || (c >= 193 && c < 259);  // root yaw, xz velocity; joint velocities
            const double x = value_at(a, t, c), y = value_at(b, 3 * t, c);
            (inc ? max_inc : max_pose) =
                std::max(inc ? max_inc : max_pose, std::abs(inc ? x / 3 - y : x - y));
        }
    // The decoder runs the 20 fps grid inside a batch of three: float rounding only.
    EXPECT_LT(max_pose, 1e-4);
    EXPECT_LT(max_inc, 1e-4);

    ASSERT_EQ(generate({"--frames", "30", "--tempo", "1", "-o", out("t1.npy").string()}).exit_code, 0);
    EXPECT_EQ(read_file(out("t1.npy")), read_file(out("f20.npy")));
    ASSERT_EQ(
        generate({"--frames", "30", "--tempo", "2", "--fps", "40", "-o", out("t2.npy").string()}).exit_code,
        0);
    EXPECT_EQ(read_file(out("t2.npy")), read_file(out("f20.npy")));
    ASSERT_EQ(generate({"--frames", "30", "--tempo", "2", "-o", out("t2_20.npy").string()}).exit_code, 0);
    EXPECT_NE(read_file(out("t2_20.npy")), read_file(out("f20.npy")));
}

TEST_F(Generate, LoopIsWholeCyclesAndInPlaceStaysOnTheSpot) {
    fs::create_directories(*dir_ / "out");
    auto r = generate({"--seconds", "2", "--loop", "-o", out("loop.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto side        = json::parse(read_file(out("loop.bvh.json")));
    const int cycles = side["request"]["loop_cycles"].get<int>();
    const int frames = side["request"]["frames"].get<int>();
    const double per = side["segments"][0]["timing"]["used"]["period"].get<double>();
    EXPECT_GE(cycles, 1);
    EXPECT_NEAR(frames, cycles * per, 0.5 + 1e-9);                         // 20 fps: a cycle of `per` frames
    EXPECT_EQ(side["segments"][0]["timing"]["used"]["ts"].get<int>(), 0);  // no lead-in
    auto p = generate({"--seconds", "2", "--loop", "--in-place", "-o", out("still.npy").string(), "--joints",
                       out("still_j.npy").string()});
    ASSERT_EQ(p.exit_code, 0) << p.describe();
    const auto j = npy(out("still_j.npy"));
    for (size_t t = 0; t < j.shape[0]; ++t) {
        EXPECT_EQ(j.values[t * 66], 0.0) << t;
        EXPECT_EQ(j.values[t * 66 + 2], 0.0) << t;
    }
}

TEST_F(Generate, StartPoseAndMixChangeWhatIsSampled) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(generate({"--frames", "30", "-o", out("plain.npy").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "40", "--seed", "9", "-o", out("pose_src.npy").string(), "--joints",
                        out("pose_src_j.npy").string()})
                  .exit_code,
              0);
    auto a = generate(
        {"--frames", "30", "--start-pose", out("pose_src.npy").string(), "-o", out("posed.npy").string()});
    ASSERT_EQ(a.exit_code, 0) << a.describe();
    EXPECT_NE(read_file(out("posed.npy")), read_file(out("plain.npy")));
    // Joints go through the same feature extraction the import uses.
    auto b = generate({"--frames", "30", "--start-pose", out("pose_src_j.npy").string(), "--start-frame", "5",
                       "-o", out("posed_j.npy").string()});
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    // ... and the output's first frame stands where source frame 5 stands (root xz).
    ASSERT_EQ(generate({"--frames", "30", "--start-pose", out("pose_src_j.npy").string(), "--start-frame",
                        "5", "-o", out("cont.npy").string(), "--joints", out("cont_j.npy").string()})
                  .exit_code,
              0);
    const auto src = npy(out("pose_src_j.npy")), cont = npy(out("cont_j.npy"));
    EXPECT_NEAR(cont.values[0], src.values[5 * 66], 1e-6);
    EXPECT_NEAR(cont.values[2], src.values[5 * 66 + 2], 1e-6);
    EXPECT_TRUE(is_input_error(generate({"--frames", "30", "--start-pose", out("pose_src.npy").string(),
                                         "--start-frame", "40", "-o", out("never.npy").string()}),
                               {"--start-frame", "39"}));
    // A mix with weight 0 is the first prompt, up to the phasor round trip of its parameters.
    ASSERT_EQ(generate({"--frames", "30", "--mix", "a person runs", "--mix-weight", "0", "-o",
                        out("mix0.npy").string()})
                  .exit_code,
              0);
    ASSERT_EQ(generate({"--frames", "30", "--mix", "a person runs", "--mix-weight", "0.5", "-o",
                        out("mix5.npy").string()})
                  .exit_code,
              0);
    const auto p = npy(out("plain.npy")), m0 = npy(out("mix0.npy")), m5 = npy(out("mix5.npy"));
    double d0 = 0, d5 = 0;
    for (size_t i = 0; i < p.values.size(); ++i) {
        d0 = std::max(d0, std::abs(p.values[i] - m0.values[i]));
        d5 = std::max(d5, std::abs(p.values[i] - m5.values[i]));
    }
    // The tiny model's walks and runs are alike, so the half mix moves the features by ~1e-3; the
    // round trip of weight 0 (float atan2/hypot of O(1) parameters) by orders of magnitude less.
    EXPECT_LT(d0, 1e-4);
    EXPECT_GT(d5, 10 * d0) << d0;
    EXPECT_GT(d5, 1e-4);
}

TEST_F(Generate, CompositionRefusesContradictions) {
    fs::create_directories(*dir_ / "bad2");
    const auto o = (*dir_ / "bad2" / "x.bvh").string();
    EXPECT_TRUE(is_input_error(generate({"--loop", "--then", "a person runs", "-o", o}), {"--loop"}));
    EXPECT_TRUE(is_input_error(generate({"--in-place", "-o", o}), {"--in-place", "--loop"}));
    EXPECT_TRUE(is_input_error(generate({"--mix-weight", "0.3", "-o", o}), {"--mix"}));
    EXPECT_TRUE(is_input_error(generate({"--start-frame", "3", "-o", o}), {"--start-pose"}));
    EXPECT_TRUE(is_input_error(
        generate({"--then", "a person runs", "--seconds", "1", "--frames", "3", "-o", o}), {"two lengths"}));
    EXPECT_TRUE(is_input_error(generate({"--timeline", o + ".json", "-o", o}), {"x.bvh.json"}));
    EXPECT_TRUE(is_input_error(generate({"--start-pose", o + ".mp4", "-o", o}), {"mp4"}));
    EXPECT_EQ(generate({"--fps", "500", "-o", o}).exit_code, 2);
    EXPECT_EQ(generate({"--tempo", "3", "-o", o}).exit_code, 2);
    EXPECT_TRUE(wrote_nothing(o, *dir_ / "bad2", 0)) << listing(*dir_ / "bad2");
}

}  // namespace
}  // namespace phasefusion::test
