// `phasefusion evaluate` end to end on a tiny model and a tiny evaluator trained in the test, over a
// dataset of 36 real clips (the tiny dataset's 9 takes under 4 names each: R-precision needs a batch
// of 32). The model is too small for its numbers to mean anything, so the test checks what the
// protocol promises whatever the model: the rows and their replications, mean and 95 % interval
// from the replications, R-precision ordered and in [0, 1], the transition table's real row equal
// to the join metrics computed here from the dataset's joints, the ways of joining as asked, a
// PAE error for every row, the same seed giving the same report, and clean failures.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "data/dataset_dir.h"
#include "eval/join_metrics.h"
#include "generation_fixture.h"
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

        // 36 clips: every tiny take 4 times, each split listing them all.
        const fs::path src = tiny_dataset(), dst = *dir_ / "data";
        for (const char* sub : {"new_joint_vecs", "new_joints", "texts"}) fs::create_directories(dst / sub);
        for (const char* f : {"Mean.npy", "Std.npy"}) fs::copy_file(src / f, dst / f);
        std::string ids;
        for (const auto& id : data::DatasetDir(src).split_ids("all"))
            for (int k = 0; k < 4; ++k) {
                const std::string to = id + "_" + std::to_string(k);
                fs::copy_file(src / "new_joint_vecs" / (id + ".npy"), dst / "new_joint_vecs" / (to + ".npy"));
                fs::copy_file(src / "new_joints" / (id + ".npy"), dst / "new_joints" / (to + ".npy"));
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
};
TempDir* Evaluate::dir_ = nullptr;
fs::path Evaluate::model_;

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

    // Transitions: the real row is the join metrics of the dataset's own joints.
    const auto& tr = rep["transitions"];
    ASSERT_EQ(tr["rows"].size(), 5u);
    std::vector<motion::JointPositions> real;
    data::DatasetDir d(*dir_ / "data");
    for (const auto& id : d.split_ids("test")) real.push_back(d.read_joints(id));
    const auto expect = eval::real_joins(real, 30);
    const auto want   = eval::summarize_joins(expect.joins, expect.jerk_level);
    const auto& got   = tr["rows"][0];
    EXPECT_EQ(got["row"], "real");
    EXPECT_EQ(got["joins"].get<int>(), expect.joins.size());
    for (const char* k : {"join_step_mm", "peak_jerk", "area_under_jerk"})
        EXPECT_NEAR(got[k].get<double>(), want[k].get<double>(), 1e-9 * (1 + std::abs(want[k].get<double>())))
            << k;
    EXPECT_NEAR(tr["config"]["real_jerk_level"].get<double>(), expect.jerk_level, 1e-12);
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
    for (const auto& row : tr["rows"]) {
        ASSERT_TRUE(row["pae_error_mm"].is_number()) << row["row"];  // the model folder's pae.pfb
        EXPECT_GT(row["pae_error_mm"].get<double>(), 0) << row["row"];
        for (const char* k : {"foot_skating_window", "foot_skating_whole"})
            EXPECT_TRUE(row[k].get<double>() >= 0 && row[k].get<double>() <= 1) << k;
    }
    EXPECT_GE(tr["loops"]["seam_error_mm"].get<double>(), 0);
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
