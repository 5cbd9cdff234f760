// `eval-diffusion`, `eval-generate` and `eval-compose` end to end on the tiny text-to-motion model,
// over datasets built in the test so that the parts of each report that come from the data can be
// worked out by hand: constant-pose clips at known distances (eval-diffusion's nearest-clip scores),
// turning clips of a known heading rate and speed (eval-generate's real rows), step clips of a known
// join (eval-compose's real row, constructed_motion.h). The generated parts are checked against what
// the report promises (counts, the settings asked for, the written motion's own scores recomputed
// here, the same output for the same seed) and bad flags against clean input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "constructed_motion.h"
#include "core/atomic_file.h"
#include "data/dataset_dir.h"
#include "generation_fixture.h"
#include "io/motion_npy.h"
#include "motion/hml_layout.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A caption file with one caption, HumanML3D's "text#tokens#from#to".
std::string caption(const std::string& verb) {
    return "a person " + verb + "#a/DET person/NOUN " + verb + "/VERB#0.0#0.0\n";
}

// A dataset folder with the tiny dataset's statistics and every split listing `ids`.
void write_splits(const fs::path& dst, const std::vector<std::string>& ids) {
    for (const char* sub : {"new_joint_vecs", "new_joints", "texts"}) fs::create_directories(dst / sub);
    for (const char* f : {"Mean.npy", "Std.npy"})
        fs::copy_file(tiny_dataset() / f, dst / f, fs::copy_options::overwrite_existing);
    std::string list;
    for (const auto& id : ids) list += id + "\n";
    for (const char* s : {"train", "val", "test"}) write_file_atomic(dst / (std::string(s) + ".txt"), list);
}

// The tiny dataset's takes (features and captions) with constructed joints of the same lengths.
std::vector<int> with_constructed_joints(const fs::path& dst, bool turning) {
    const fs::path src = tiny_dataset();
    const auto ids     = data::DatasetDir(src).split_ids("all");
    write_splits(dst, ids);
    std::vector<int> frames;
    for (const auto& id : ids) {
        fs::copy_file(src / "new_joint_vecs" / (id + ".npy"), dst / "new_joint_vecs" / (id + ".npy"));
        fs::copy_file(src / "texts" / (id + ".txt"), dst / "texts" / (id + ".txt"));
        const int T = data::DatasetDir(src).read_joints(id).n_frames;
        io::write_joints_npy(dst / "new_joints" / (id + ".npy"),
                             turning ? turning_clip(T, 0.01) : step_clip(T));
        frames.push_back(T);
    }
    return frames;
}

class EvalCommands : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_   = new TempDir();
        model_ = diffusion_model_dir(*dir_, "m");
        auto t = run(train_diffusion_args(model_, tiny_generation_config(*dir_)), 300);
        ASSERT_EQ(t.exit_code, 0) << t.describe();
    }
    static void TearDownTestSuite() { delete dir_; }
    static TempDir* dir_;
    static fs::path model_;
};
TempDir* EvalCommands::dir_ = nullptr;
fs::path EvalCommands::model_;

// eval-diffusion's clips: 48 frames, every ric joint at (d, 0, 0) in every frame, the rest zero.
// Labels (first captions) walks: d 0, 0.25; runs: 1, 1.125; jumps: 0.5, 2. The aligned distance of
// two clips is then |d - d'| at every offset.
constexpr double kD[]     = {0, 0.25, 1, 1.125, 0.5, 2};
const char* const kVerb[] = {"walks", "walks", "runs", "runs", "jumps", "jumps"};
constexpr int kClipFrames = 48;

TEST_F(EvalCommands, DiffusionScoresAreTheNearestClipDistancesOfWhatItWrote) {
    const fs::path data = *dir_ / "dd";
    std::vector<std::string> ids;
    for (int c = 0; c < 6; ++c) ids.push_back("c" + std::to_string(c));
    write_splits(data, ids);
    const motion::HmlLayout L(22);
    for (int c = 0; c < 6; ++c) {
        motion::FeatureFrames f(kClipFrames, L.dim);
        for (int t = 0; t < kClipFrames; ++t)
            for (int j = 0; j < 21; ++j) f.row(t)[L.ric.begin + 3 * j] = static_cast<float>(kD[c]);
        io::write_features_npy(data / "new_joint_vecs" / (ids[c] + ".npy"), f);
        write_file_atomic(data / "texts" / (ids[c] + ".txt"), caption(kVerb[c]));
    }
    auto args = [&](const std::string& out) {
        return std::vector<std::string>{"eval-diffusion",
                                        "--model",
                                        model_.string(),
                                        "--data",
                                        data.string(),
                                        "--guidance",
                                        "1.5",
                                        "--steps",
                                        "2",
                                        "--frames",
                                        "40",
                                        "--window",
                                        "40",
                                        "--samples-dir",
                                        (*dir_ / "samples").string(),
                                        "--n-write",
                                        "3",
                                        "--threads",
                                        "1",
                                        "--json",
                                        (*dir_ / out).string()};
    };
    auto r = run(args("d1.json"), 120);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json rep = json::parse(read_file(*dir_ / "d1.json"));
    EXPECT_EQ(json::parse(r.out), rep) << "stdout always gets the report";
    EXPECT_EQ(rep["n_labels"].get<int>(), 3);
    EXPECT_EQ(rep["n_clips"].get<int>(), 6);
    EXPECT_EQ(rep["sampler"], "ddim");
    EXPECT_EQ(rep["steps"].get<int>(), 2);
    EXPECT_EQ(rep["frames"].get<int>(), 40);
    EXPECT_EQ(rep["window"].get<int>(), 40);

    // The real reference, by hand: each label's first clip against the other five.
    //   walks (d 0): same 0.25 (c1), other 0.5 (c4), nearest c1: a hit;
    //   runs (d 1): same 0.125 (c3), other 0.5 (c4): a hit;
    //   jumps (d 0.5): same 1.5 (c5), other 0.25 (c1): a miss.
    const auto& real = rep["real_reference"];
    EXPECT_NEAR(real["same_mm"].get<double>(), (250 + 125 + 1500) / 3.0, 1e-6);
    EXPECT_NEAR(real["other_mm"].get<double>(), (500 + 500 + 250) / 3.0, 1e-6);
    EXPECT_NEAR(real["top1"].get<double>(), 2 / 3.0, 1e-12);
    EXPECT_EQ(real["n"].get<int>(), 3);

    // One entry per scale asked for, and the written samples' scale (2.5) added after them.
    const auto& sweep = rep["sweep"];
    ASSERT_EQ(sweep.size(), 2u);
    EXPECT_EQ(sweep[0]["guidance"].get<double>(), 1.5);
    EXPECT_EQ(sweep[1]["guidance"].get<double>(), 2.5);
    const auto& per_label = sweep[1]["per_label"];
    ASSERT_EQ(per_label.size(), 3u);
    // Every label's sample was written (3 of 3): its scores recomputed from the written features.
    // The clips are constant, so every offset gives the same distance: the mean over the 40
    // frames and 21 joints of |ric - (d, 0, 0)|.
    double same_sum = 0, other_sum = 0, hits = 0;
    const std::string verbs[] = {"walks", "runs", "jumps"};
    for (int i = 0; i < 3; ++i) {
        const auto& e = per_label[i];
        EXPECT_EQ(e["label"], "a person " + verbs[i]);
        ASSERT_TRUE(e.contains("features")) << e.dump();
        const auto g = io::read_features_npy(e["features"].get<std::string>(), L.dim);
        ASSERT_EQ(g.n_frames, 40);
        double same = std::numeric_limits<double>::infinity(), other = same, best = same;
        std::string nearest;
        for (int c = 0; c < 6; ++c) {
            double d = 0;
            for (int t = 0; t < 40; ++t)
                for (int j = 0; j < 21; ++j) {
                    const float* p = g.row(t) + L.ric.begin + 3 * j;
                    d += std::sqrt((p[0] - kD[c]) * (p[0] - kD[c]) + double(p[1]) * p[1] +
                                   double(p[2]) * p[2]) /
                         (40 * 21);
                }
            (kVerb[c] == verbs[i] ? same : other) = std::min(kVerb[c] == verbs[i] ? same : other, d);
            if (d < best) best = d, nearest = ids[c];
        }
        EXPECT_NEAR(e["same_mm"].get<double>(), 1000 * same, 1e-4 * (1 + 1000 * same)) << verbs[i];
        EXPECT_NEAR(e["other_mm"].get<double>(), 1000 * other, 1e-4 * (1 + 1000 * other)) << verbs[i];
        EXPECT_EQ(e["nearest"], nearest) << verbs[i];
        EXPECT_EQ(e["top1"].get<bool>(), kVerb[nearest[1] - '0'] == verbs[i]) << verbs[i];
        same_sum += e["same_mm"].get<double>();
        other_sum += e["other_mm"].get<double>();
        hits += e["top1"].get<bool>();
    }
    // One sample a label: the scale's scores are the mean of its labels'.
    EXPECT_NEAR(sweep[1]["same_mm"].get<double>(), same_sum / 3, 1e-9 * same_sum);
    EXPECT_NEAR(sweep[1]["other_mm"].get<double>(), other_sum / 3, 1e-9 * other_sum);
    EXPECT_NEAR(sweep[1]["top1"].get<double>(), hits / 3, 1e-12);
    EXPECT_EQ(sweep[1]["n"].get<int>(), 3);

    // The same seed gives the same report; a scale out of range is an input error naming the flag.
    auto again = run(args("d2.json"), 120);
    ASSERT_EQ(again.exit_code, 0) << again.describe();
    EXPECT_EQ(read_file(*dir_ / "d1.json"), read_file(*dir_ / "d2.json"));
    auto bad = args("bad.json");
    bad[6]   = "1.5,200";
    auto b   = run(bad, 120);
    EXPECT_TRUE(is_input_error(b, {"--guidance"}));
    EXPECT_FALSE(fs::exists(*dir_ / "bad.json"));
}

// eval-generate's real rows: every clip turns at 0.01 rad a frame and walks 1.25 m/s.
TEST_F(EvalCommands, GenerateRealRootRowsAreTheClipsHeadingAndSpeed) {
    const fs::path data = *dir_ / "dg";
    with_constructed_joints(data, true);
    // The labels: first captions, in first-seen order over the split, with their clip counts.
    std::vector<std::string> labels;
    std::map<std::string, int> n_clips;
    for (const auto& id : data::DatasetDir(data).split_ids("train")) {
        const std::string text  = read_file(data / "texts" / (id + ".txt"));
        const std::string first = text.substr(0, text.find('#'));
        if (!n_clips.count(first)) labels.push_back(first);
        ++n_clips[first];
    }
    auto args = [&](const std::string& out) {
        return std::vector<std::string>{"eval-generate",
                                        "--model",
                                        model_.string(),
                                        "--data",
                                        data.string(),
                                        "--frames",
                                        "40",
                                        "--seeds",
                                        "2",
                                        "--steps",
                                        "2",
                                        "--prompt",
                                        "a person ambles",
                                        "--threads",
                                        "1",
                                        "--no-progress",
                                        "--json",
                                        (*dir_ / out).string()};
    };
    auto r = run(args("g1.json"), 120);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json rep = json::parse(read_file(*dir_ / "g1.json"));
    EXPECT_EQ(rep["frames"].get<int>(), 40);
    EXPECT_EQ(rep["seeds"].get<int>(), 2);
    EXPECT_EQ(rep["steps"].get<int>(), 2);
    ASSERT_EQ(rep["labels"].size(), labels.size());
    const double heading = 0.01 * 180 / M_PI * 200;  // 114.59 degrees per 10 s
    for (size_t i = 0; i < labels.size(); ++i) {
        const auto& row = rep["labels"][i];
        EXPECT_EQ(row["label"], labels[i]);
        EXPECT_EQ(row["n_clips"].get<int>(), n_clips[labels[i]]);
        const auto rh = row["real"]["heading_deg_per_10s"].get<std::vector<double>>();
        const auto rs = row["real"]["speed_mps"].get<std::vector<double>>();
        ASSERT_EQ(rh.size(), static_cast<size_t>(n_clips[labels[i]]));
        ASSERT_EQ(rs.size(), rh.size());
        for (double h : rh) EXPECT_NEAR(h, heading, 1e-4 * heading) << labels[i];
        for (double s : rs) EXPECT_NEAR(s, 1.25, 1e-9) << labels[i];
        EXPECT_NEAR(row["real"]["heading_mean"].get<double>(), heading, 1e-4 * heading);
        EXPECT_NEAR(row["real"]["speed_mean"].get<double>(), 1.25, 1e-9);
        // One generated motion per seed, the mean over them.
        const auto gs = row["generated"]["speed_mps"].get<std::vector<double>>();
        ASSERT_EQ(gs.size(), 2u);
        ASSERT_EQ(row["generated"]["heading_deg_per_10s"].size(), 2u);
        EXPECT_NEAR(row["generated"]["speed_mean"].get<double>(), (gs[0] + gs[1]) / 2, 1e-12);
        EXPECT_GT(row["n_windows"].get<int>(), 0) << labels[i];
    }
    ASSERT_EQ(rep["prompts"].size(), 1u);
    const auto& p = rep["prompts"][0];
    EXPECT_EQ(p["text"], "a person ambles");
    EXPECT_TRUE(n_clips.count(p["nearest_label"].get<std::string>())) << p.dump();

    auto again = run(args("g2.json"), 120);
    ASSERT_EQ(again.exit_code, 0) << again.describe();
    EXPECT_EQ(read_file(*dir_ / "g1.json"), read_file(*dir_ / "g2.json"));
    auto bad = args("bad.json");
    bad[6]   = "1";  // --frames
    EXPECT_TRUE(is_input_error(run(bad, 60), {"--frames"}));
    EXPECT_FALSE(fs::exists(*dir_ / "bad.json"));
}

// eval-compose's real row: the step clips' joins, by hand; the generated rows as many as it lists.
TEST_F(EvalCommands, ComposeRealRowIsTheStepClipsJoins) {
    const fs::path data = *dir_ / "dc";
    const auto frames   = with_constructed_joints(data, false);
    auto r = run({"eval-compose", "--model", model_.string(), "--data", data.string(), "--seeds", "1",
                  "--steps", "1", "--threads", "1", "--no-progress", "--json", (*dir_ / "c.json").string()},
                 300);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json rep = json::parse(read_file(*dir_ / "c.json"));
    EXPECT_EQ(rep["data"]["clips"].get<int>(), 9);
    const auto want = step_join_expect(frames, 30);
    const auto& got = rep["real"];
    auto near       = [](const json& v, double w, const char* what) {
        EXPECT_NEAR(v.get<double>(), w, 1e-9 * (1 + std::abs(w))) << what;
    };
    EXPECT_EQ(got["joins"].get<int>(), 9);
    near(got["join_step_mm"], want.join_step_mm, "join_step_mm");
    near(got["join_step_over_median_step"], want.step_over_median, "step / median step");
    near(got["peak_jerk"], want.peak_jerk, "peak_jerk");
    near(got["area_under_jerk"], want.area_under_jerk, "area_under_jerk");
    near(got["jerk_level"], want.jerk_level, "jerk_level");
    ASSERT_EQ(got["mean_jerk_curve"].size(), 27u);
    for (size_t k = 0; k < 27; ++k)
        near(got["mean_jerk_curve"][k], want.mean_jerk_curve[k], "mean_jerk_curve");

    // 5 prompt pairs x 1 seed; the variants: 6 blends x (no pose, pose 0.5, pose 1, pose paper).
    const auto& tr = rep["transitions"];
    EXPECT_EQ(tr["pairs"].size(), 5u);
    EXPECT_EQ(tr["variants"].size(), 24u);
    for (int blend : {0, 4, 10, 20, 30, 45})
        for (const std::string pose :
             {"no pose", "pose guidance 0.5", "pose guidance 1", "pose guidance paper"}) {
            const std::string name = pose + ", blend " + std::to_string(blend);
            ASSERT_TRUE(tr["variants"].contains(name)) << name;
            EXPECT_EQ(tr["variants"][name]["joins"].get<int>(), 5) << name;
            EXPECT_EQ(tr["variants"][name]["blend_frames"].get<int>(), blend) << name;
            EXPECT_EQ(tr["variants"][name]["join_pose"].get<bool>(), pose != "no pose") << name;
        }
    EXPECT_EQ(tr["generated_without_join"]["joins"].get<int>(), 5);
    EXPECT_EQ(rep["start_pose"]["pairs"].size(), 10u);

    auto bad = run({"eval-compose", "--model", model_.string(), "--data", data.string(), "--seeds", "0",
                    "--json", (*dir_ / "bad.json").string()},
                   60);
    EXPECT_TRUE(is_input_error(bad, {"--seeds"}));
    EXPECT_FALSE(fs::exists(*dir_ / "bad.json"));
}

}  // namespace
}  // namespace phasefusion::test
