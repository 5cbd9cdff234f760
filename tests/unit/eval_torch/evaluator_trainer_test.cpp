#include "eval/evaluator_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "data/dataset_dir.h"
#include "eval/guo_evaluator.h"
#include "io/bundle_file.h"
#include "io/npy.h"
#include "support/temp_dir.h"

namespace phasefusion::eval {
namespace {

namespace fs       = std::filesystem;
constexpr int kDim = 12;

// A synthetic dataset: two kinds of motion (a slow and a fast sine per feature) with captions that
// say which, 20 train / 8 val / 40 test clips, and a 4-d word vectors file for its words.
struct TinyDataset {
    fs::path root, vectors;
};

TinyDataset make_dataset(const test::TempDir& dir) {
    TinyDataset d{dir / "data", dir / "vectors.json"};
    fs::create_directories(d.root / "new_joint_vecs");
    fs::create_directories(d.root / "texts");
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    auto write_split = [&](const std::string& split, int n) {
        std::ofstream ids(d.root / (split + ".txt"));
        for (int i = 0; i < n; ++i) {
            const std::string id = split + std::to_string(i);
            ids << id << "\n";
            const bool fast = i % 2 == 1;
            const int T     = 44 + 3 * (i % 5);
            std::vector<float> f(static_cast<size_t>(T) * kDim);
            for (int t = 0; t < T; ++t)
                for (int k = 0; k < kDim; ++k)
                    f[static_cast<size_t>(t) * kDim + k] =
                        std::sin((fast ? 0.9f : 0.15f) * static_cast<float>(t) + static_cast<float>(k)) +
                        0.1f * u(rng);
            io::write_npy_f32(d.root / "new_joint_vecs" / (id + ".npy"), {static_cast<size_t>(T), kDim}, f);
            std::ofstream txt(d.root / "texts" / (id + ".txt"));
            if (fast)
                txt << "a person runs fast#a/DET person/NOUN run/VERB fast/ADV#0.0#0.0\n";
            else
                txt << "a person walks slowly#a/DET person/NOUN walk/VERB slowly/ADV#0.0#0.0\n";
        }
    };
    write_split("train", 20);
    write_split("val", 8);
    write_split("test", 40);
    io::write_npy_f32(d.root / "Mean.npy", {kDim}, std::vector<float>(kDim, 0.f));
    io::write_npy_f32(d.root / "Std.npy", {kDim}, std::vector<float>(kDim, 1.f));
    std::ofstream v(d.vectors);
    v << "{\"dimensions\": 4, \"vectors\": {"
      << "\"a\": [0.1, 0.2, 0.3, 0.4, 1, 0], \"person\": [0.5, -0.1, 0.2, 0.0, 1, 1], "
      << "\"run\": [1, 0, 0, 0, 1, 2], \"walk\": [0, 1, 0, 0, 1, 3], \"fast\": [0, 0, 1, 0, 1, 4], "
      << "\"slowly\": [0, 0, 0, 1, 1, 5], \"unk\": [0.2, 0.2, 0.2, 0.2, 1, 6]}}";
    return d;
}

EvaluatorTrainConfig tiny_train_config(const TinyDataset& d) {
    EvaluatorTrainConfig c;
    c.evaluator.dim_pose                = kDim;
    c.evaluator.dim_word                = 4;
    c.evaluator.dim_text_hidden         = 8;
    c.evaluator.dim_motion_hidden       = 8;
    c.evaluator.dim_coemb_hidden        = 8;
    c.evaluator.dim_movement_enc_hidden = 8;
    c.evaluator.dim_movement_latent     = 8;
    c.evaluator.max_motion_length       = 40;
    c.word_vectors                      = d.vectors.string();
    c.threads                           = 1;
    c.movement_steps                    = 10;
    c.match_steps                       = 20;
    c.movement_batch                    = 8;
    c.movement_window                   = 16;
    c.batch_size                        = 8;
    c.lr                                = 1e-3;
    c.validate_every                    = 5;
    c.checkpoint_every                  = 5;
    return c;
}

TEST(EvaluatorTrainer, ConfigJSONIsStrict) {
    EvaluatorTrainConfig c;
    c.evaluator.dim_word = 100;
    auto d               = EvaluatorTrainConfig::from_json(c.to_json(), "t");
    EXPECT_EQ(d.to_json(), c.to_json());
    EXPECT_THROW((void)EvaluatorTrainConfig::from_json("{\"batch\": 3}", "t"), Error);
    EXPECT_THROW((void)EvaluatorTrainConfig::from_json("{\"evaluator\": {\"dim_posee\": 3}}", "t"), Error);
    EXPECT_THROW((void)EvaluatorTrainConfig::from_json("{\"movement_window\": 18}", "t"), Error);
}

TEST(EvaluatorTrainer, TrainsResumesAndMeasuresItself) {
    test::TempDir dir;
    auto d = make_dataset(dir);
    EvaluatorTrainOptions o;
    o.data_dir = d.root;
    o.out      = dir / "eval" / "evaluator.pfb";
    o.config   = tiny_train_config(d);
    o.quiet    = true;
    auto s     = train_evaluator(o);
    EXPECT_EQ(s.movement_steps, 10);
    EXPECT_EQ(s.match_steps, 20);
    EXPECT_EQ(s.quality.n_pairs, 40);
    EXPECT_EQ(s.quality.n_rows, 32);
    for (double r : s.quality.r_precision) EXPECT_TRUE(r >= 0 && r <= 1);
    EXPECT_LE(s.quality.r_precision[0], s.quality.r_precision[2]);
    auto e = GuoEvaluator::load(o.out);
    EXPECT_EQ(e.config().dim_word, 4);
    EXPECT_EQ(e.vocabulary()[0], "unk");
    auto j = nlohmann::json::parse(io::BundleReader::open(o.out).json());
    EXPECT_TRUE(j.contains("quality"));
    EXPECT_TRUE(j.contains("training"));
    EXPECT_FALSE(j.contains("checkpoint"));
    EXPECT_EQ(j["quality"]["r_precision"].size(), 3u);
    EXPECT_TRUE(fs::exists(evaluator_checkpoint_path(o.out)));
    // Quality of the stored model, recomputed, is the stored one.
    auto q = evaluator_quality(e, data::DatasetDir(d.root), "test", 32, 0);
    EXPECT_DOUBLE_EQ(q.r_precision[0], j["quality"]["r_precision"][0].get<double>());

    // A checkpoint of another configuration is refused (time and threads may change).
    auto o2          = o;
    o2.config.margin = 5;
    EXPECT_THROW((void)train_evaluator(o2), Error);

    // A run stopped by its time budget continues from its checkpoint under a larger one.
    test::TempDir dir2;
    auto o3                  = o;
    o3.out                   = dir2 / "evaluator.pfb";
    auto o3a                 = o3;
    o3a.config.time_budget_s = 0.2;
    (void)train_evaluator(o3a);
    auto ck = nlohmann::json::parse(io::BundleReader::open(evaluator_checkpoint_path(o3.out)).json());
    EXPECT_LE(ck["checkpoint"]["step"].get<int>(), 20);
    auto s3  = train_evaluator(o3);
    auto ck3 = nlohmann::json::parse(io::BundleReader::open(evaluator_checkpoint_path(o3.out)).json());
    EXPECT_EQ(ck3["checkpoint"]["stage"], 2);
    EXPECT_EQ(ck3["checkpoint"]["step"], 20);
    EXPECT_EQ(s3.quality.n_pairs, 40);
}

}  // namespace
}  // namespace phasefusion::eval
