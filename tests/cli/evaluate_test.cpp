// `phasefusion evaluate` end to end on a tiny model and a tiny evaluator trained in the test, over a
// dataset of 36 real clips (the tiny dataset's 9 takes under 4 names each: R-precision needs a batch
// of 32). The model is too small for its numbers to mean anything, so the test checks what the
// protocol promises whatever the model: the rows and their replications, mean and 95 % interval
// from the replications, R-precision ordered and in [0, 1], the ways of joining as asked, the same
// seed giving the same report, and clean failures. The transition table's real row is checked
// against values worked out by hand: the dataset's joints are constructed step clips
// (constructed_motion.h), whose join step, jerk, jerk level and foot skating are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "constructed_motion.h"
#include "core/atomic_file.h"
#include "data/dataset_dir.h"
#include "generation_fixture.h"
#include "io/motion_npy.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Evaluate : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_   = new TempDir();
        model_ = diffusion_model_dir(*dir_, "m");
        auto t = run(train_diffusion_args(model_, tiny_generation_config(*dir_)), 300);
        ASSERT_EQ(t.exit_code, 0) << t.describe();

        // 36 clips: every tiny take 4 times, each split listing them all; their joints are step clips
        // of the take's length (the features, which table 1 and the PAE read, are the take's).
        const fs::path src = tiny_dataset(), dst = *dir_ / "data";
        for (const char* sub : {"new_joint_vecs", "new_joints", "texts"}) fs::create_directories(dst / sub);
        for (const char* f : {"Mean.npy", "Std.npy"}) fs::copy_file(src / f, dst / f);
        std::string ids;
        for (const auto& id : data::DatasetDir(src).split_ids("all"))
            for (int k = 0; k < 4; ++k) {
                const std::string to = id + "_" + std::to_string(k);
                fs::copy_file(src / "new_joint_vecs" / (id + ".npy"), dst / "new_joint_vecs" / (to + ".npy"));
                const int T = data::DatasetDir(src).read_joints(id).n_frames;
                io::write_joints_npy(dst / "new_joints" / (to + ".npy"), step_clip(T));
                frames_.push_back(T);
                fs::copy_file(src / "texts" / (id + ".txt"), dst / "texts" / (to + ".txt"));
                ids += to + "\n";
            }
        for (const char* s : {"train", "val", "test"})
            write_file_atomic(dst / (std::string(s) + ".txt"), ids);

        const json ec = {{"evaluator",
                          {{"dim_pose", 263},
                           {"dim_word", 4},
                           {"dim_text_hidden", 8},
                           {"dim_motion_hidden", 8},
                           {"dim_coemb_hidden", 8},
                           {"dim_movement_enc_hidden", 8},
                           {"dim_movement_latent", 8}}},
                         {"word_vectors", (*dir_ / "vectors.json").string()},
                         {"threads", 1},
                         {"movement_steps", 4},
                         {"match_steps", 6},
                         {"movement_batch", 8},
                         {"movement_window", 16},
                         {"batch_size", 8},
                         {"validate_every", 3},
                         {"checkpoint_every", 3}};
        write_file_atomic(*dir_ / "eval.json", ec.dump());
        auto e = run({"train-evaluator", "--data", dst.string(), "--out", (*dir_ / "evaluator.pfb").string(),
                      "--config", (*dir_ / "eval.json").string(), "--threads", "1", "--no-progress"},
                     300);
        ASSERT_EQ(e.exit_code, 0) << e.describe();
    }
    static void TearDownTestSuite() { delete dir_; }

    static std::vector<std::string> args(const std::string& out) {
        return {"evaluate",
                "--model",
                model_.string(),
                "--evaluator",
                (*dir_ / "evaluator.pfb").string(),
                "--data",
                (*dir_ / "data").string(),
                "--lengths",
                "1,3",
                "--replications",
                "2",
                "--mm-captions",
                "2",
                "--mm-repeats",
                "2",
                "--steps",
                "2",
                "--transitions",
                "3",
                "--transition-loops",
                "1",
                "--threads",
                "1",
                "--no-progress",
                "--json",
                (*dir_ / out).string(),
                "--markdown",
                (*dir_ / (out + ".md")).string()};
    }

    static TempDir* dir_;
    static fs::path model_;
    static std::vector<int> frames_;  // of each clip
};
TempDir* Evaluate::dir_ = nullptr;
fs::path Evaluate::model_;
std::vector<int> Evaluate::frames_;

TEST_F(Evaluate, TableOneAndTransitionsKeepTheirPromises) {
    auto r = run(args("a.json"), 600);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json rep = json::parse(read_file(*dir_ / "a.json"));
    EXPECT_EQ(rep["data"]["clips"].get<int>(), 36);

    // Table 1: the paper's rows, 2 replications each, mean and interval from them.
    const auto& rows = rep["settings"].at(0)["rows"];
    std::vector<std::string> names;
    for (const auto& row : rows) names.push_back(row["row"]);
    EXPECT_EQ(names,
              (std::vector<std::string>{"real", "ours", "ours (repetition, 3x)", "ours (generative, 3x)"}));
    for (const auto& row : rows) {
        for (const char* m :
             {"R_precision_top1", "R_precision_top2", "R_precision_top3", "FID", "MM_Dist", "Diversity"}) {
            const auto v = row[m]["values"].get<std::vector<double>>();
            ASSERT_EQ(v.size(), 2u) << row["row"] << " " << m;
            const double mean = (v[0] + v[1]) / 2, sd = std::abs(v[0] - v[1]) / std::sqrt(2.0);
            EXPECT_NEAR(row[m]["mean"].get<double>(), mean, 1e-12);
            EXPECT_NEAR(row[m]["ci95"].get<double>(), 1.96 * sd / std::sqrt(2.0), 1e-12);
            for (double x : v) EXPECT_TRUE(std::isfinite(x)) << m;
        }
        for (int i = 0; i < 2; ++i) {
            const double t1 = row["R_precision_top1"]["values"][i], t2 = row["R_precision_top2"]["values"][i],
                         t3 = row["R_precision_top3"]["values"][i];
            EXPECT_TRUE(0 <= t1 && t1 <= t2 && t2 <= t3 && t3 <= 1) << t1 << " " << t2 << " " << t3;
        }
        EXPECT_EQ(row["MultiModality"].is_null(), row["row"] == "real");
    }

    // Transitions: the real row is the step clips' joins at their middle frame, worked out by hand.
    const auto& tr = rep["transitions"];
    ASSERT_EQ(tr["rows"].size(), 5u);
    ASSERT_EQ(frames_.size(), 36u);
    for (int T : frames_) ASSERT_GE(T, 34) << "every take must hold a 30-frame jerk window";
    const auto want = step_join_expect(frames_, 30);
    const auto& got = tr["rows"][0];
    EXPECT_EQ(got["row"], "real");
    EXPECT_EQ(got["joins"].get<int>(), 36);
    EXPECT_EQ(tr["config"]["real_takes"].get<int>(), 36);
    auto near = [](const json& v, double w, const char* what) {
        EXPECT_NEAR(v.get<double>(), w, 1e-9 * (1 + std::abs(w))) << what;
    };
    near(got["join_step_mm"], want.join_step_mm, "join_step_mm");  // 86.49 mm
    near(got["join_step_over_median_step"], want.step_over_median, "step / median step");
    near(got["peak_jerk"], want.peak_jerk, "peak_jerk");  // 4 s_max = 0.34375
    near(got["area_under_jerk"], want.area_under_jerk, "area_under_jerk");
    near(tr["config"]["real_jerk_level"], want.jerk_level, "real_jerk_level");
    ASSERT_EQ(got["mean_jerk_curve"].size(), want.mean_jerk_curve.size());
    for (size_t k = 0; k < want.mean_jerk_curve.size(); ++k)
        near(got["mean_jerk_curve"][k], want.mean_jerk_curve[k], "mean_jerk_curve");
    near(got["foot_skating_whole"], want.skating_whole, "foot_skating_whole");
    near(got["foot_skating_window"], want.skating_window, "foot_skating_window");  // 14 / 29
    near(tr["loops"]["real_median_frame_step_mm"], want.median_step_mm, "real_median_frame_step_mm");  // 62.5
    const int blends[] = {0, 0, 30, 30};
    const bool poses[] = {false, true, false, true};
    for (int i = 0; i < 4; ++i) {
        const auto& row = tr["rows"][i + 1];
        EXPECT_EQ(row["joins"].get<int>(), 3);
        EXPECT_EQ(row["blend_frames"].get<int>(), blends[i]);
        EXPECT_EQ(row["start_pose"].get<bool>(), poses[i]);
        // The clean-up: the row is the cleaned motion, "raw" the same motion before it; one rigid
        // skeleton after, stretching bones before; the same joins measured.
        ASSERT_TRUE(row.contains("raw")) << row["row"];
        EXPECT_EQ(row["raw"]["joins"].get<int>(), 3);
        EXPECT_LT(row["bone_length_spread_mm"].get<double>(), 1e-6);
        EXPECT_GT(row["raw"]["bone_length_spread_mm"].get<double>(), 1.0);
        EXPECT_LE(row["below_floor_mm"].get<double>(), 1e-6);
    }
    // The PAE column (the model folder's pae.pfb, a network): one join per take (all 36 hold its
    // 32-frame window) or per generated pair, and the summary is its curve's: the mean over the
    // window, and the mean over the 10 frames nearest the join.
    ASSERT_EQ(tr["config"]["pae_window_frames"].get<int>(), 32);
    for (const auto& row : tr["rows"]) {
        ASSERT_TRUE(row["pae_error_mm"].is_number()) << row["row"];
        EXPECT_EQ(row["pae_joins"].get<int>(), row["row"] == "real" ? 36 : 3) << row["row"];
        const auto curve = row["pae_error_curve_mm"].get<std::vector<double>>();
        ASSERT_EQ(curve.size(), 32u) << row["row"];
        double all = 0, centre = 0;
        for (size_t t = 0; t < 32; ++t) {
            EXPECT_TRUE(std::isfinite(curve[t]) && curve[t] > 0) << row["row"] << " frame " << t;
            all += curve[t] / 32;
            if (t >= 11 && t < 21) centre += curve[t] / 10;
        }
        EXPECT_NEAR(row["pae_error_mm"].get<double>(), all, 1e-9 * all) << row["row"];
        EXPECT_NEAR(row["pae_error_at_join_mm"].get<double>(), centre, 1e-9 * centre) << row["row"];
        for (const char* k : {"foot_skating_window", "foot_skating_whole"})
            EXPECT_TRUE(row[k].get<double>() >= 0 && row[k].get<double>() <= 1) << k;
    }
    // The loops' seams: the clean-up closes a loop's seam (docs/cleanup.md: the frame after the last
    // is the first again, its root's xz drift apart), so the seam error, frame T against frame 0
    // moved by the drift, is zero (measured 1.2e-13 mm) while the step into frame T is a real step
    // (measured 64.7 mm): the seam not drift-corrected, or taken from frame T - 1, fails.
    EXPECT_LT(tr["loops"]["seam_error_mm"].get<double>(), 1e-6);
    EXPECT_GT(tr["loops"]["seam_step_mm"].get<double>(), 1.0);
    const std::string md = read_file(*dir_ / "a.json.md");
    EXPECT_NE(md.find("| ours (generative, 3x) |"), std::string::npos);
    EXPECT_NE(md.find("### Transitions"), std::string::npos);

    // The same seed gives the same report, bit for bit.
    auto again = run(args("b.json"), 600);
    ASSERT_EQ(again.exit_code, 0) << again.describe();
    EXPECT_EQ(read_file(*dir_ / "a.json"), read_file(*dir_ / "b.json"));
}

TEST_F(Evaluate, BadRequestsExitTwoAndWriteNothing) {
    for (const auto& [flag, value] : {std::pair<std::string, std::string>{"--modes", "rerun"},
                                      {"--lengths", "0"},
                                      {"--transitions", "-1"},
                                      {"--steps", "2,x"}}) {
        auto a = args("bad.json");
        a.insert(a.end(), {flag, value});
        auto r = run(a, 120);
        EXPECT_EQ(r.exit_code, 2) << flag << " " << r.describe();
        EXPECT_FALSE(fs::exists(*dir_ / "bad.json")) << flag;
    }
}

}  // namespace
}  // namespace phasefusion::test
