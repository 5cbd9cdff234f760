#include "eval/evaluator_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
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

// A synthetic dataset: kinds of motion (a sine per feature at one frequency per kind) with captions
// that say which, 20 train / 8 val / 40 test clips, and a 4-d word vectors file for its words. Two
// kinds: "a person walks slowly" (slow) and "a person runs fast"; four: walks/runs x slowly/fast.
struct TinyDataset {
    fs::path root, vectors;
};

TinyDataset make_dataset(const test::TempDir& dir, int n_kinds = 2, int n_train = 20) {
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
            const int kind  = i % n_kinds;
            const bool fast = n_kinds == 2 ? kind == 1 : kind % 2 == 1;
            const bool run  = n_kinds == 2 ? kind == 1 : kind >= 2;
            const float w   = n_kinds == 2 ? (fast ? 0.9f : 0.15f) : 0.15f + 0.25f * static_cast<float>(kind);
            const int T     = 44 + 3 * (i % 5);
            std::vector<float> f(static_cast<size_t>(T) * kDim);
            for (int t = 0; t < T; ++t)
                for (int k = 0; k < kDim; ++k)
                    f[static_cast<size_t>(t) * kDim + k] =
                        std::sin(w * static_cast<float>(t) + static_cast<float>(k)) + 0.1f * u(rng);
            io::write_npy_f32(d.root / "new_joint_vecs" / (id + ".npy"), {static_cast<size_t>(T), kDim}, f);
            std::ofstream txt(d.root / "texts" / (id + ".txt"));
            const std::string verb = run ? "run" : "walk", adv = fast ? "fast" : "slowly";
            txt << "a person " << verb << "s " << adv << "#a/DET person/NOUN " << verb << "/VERB " << adv
                << "/ADV#0.0#0.0\n";
        }
    };
    write_split("train", n_train);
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

// Four kinds of motion whose captions say which: long enough a training (50 + 400 steps, lr 1e-2)
// to separate them. A caption is shared by the clips of its kind, so its distances to them tie and
// top-k ranks within the kind by index: an evaluator that separates the kinds perfectly scores
// R-precision (1, 2, 3) / 8 on batches of 32 with 8 clips of each kind, four times chance (k / 32).
// Measured here: exactly that (0.125, 0.25, 0.375), MM-Dist 2.2 against 8.4 for mismatched pairs;
// 20 steps at lr 1e-3 (the test above) score chance, (1, 2, 3) / 32, and distances 4.54 / 4.53.
EvaluatorTrainOptions separable_options(const TinyDataset& d, const fs::path& out) {
    EvaluatorTrainOptions o;
    o.data_dir                = d.root;
    o.out                     = out;
    o.config                  = tiny_train_config(d);
    o.config.movement_steps   = 50;
    o.config.match_steps      = 400;
    o.config.lr               = 1e-2;
    o.config.validate_every   = 10;
    o.config.checkpoint_every = 10;
    o.quiet                   = true;
    return o;
}

// Every F32 tensor of two evaluator files, bit for bit; the number compared.
int expect_same_weights(const fs::path& a, const fs::path& b) {
    auto ra = io::BundleReader::open(a), rb = io::BundleReader::open(b);
    EXPECT_EQ(ra.names(), rb.names());
    int n = 0;
    for (const auto& name : ra.names()) {
        const auto ta = ra.tensor(name);
        if (ta.dtype != io::BundleDType::F32) continue;
        const auto va = ra.f32(name, ta.shape), vb = rb.f32(name, ta.shape);
        EXPECT_EQ(va.size(), vb.size()) << name;
        if (va.size() != vb.size()) continue;
        const auto diff = std::mismatch(va.begin(), va.end(), vb.begin());
        EXPECT_TRUE(diff.first == va.end())
            << name << "[" << (diff.first - va.begin()) << "]: " << *diff.first << " vs " << *diff.second;
        ++n;
    }
    return n;
}

struct Stop {};

TEST(EvaluatorTrainer, SeparatesKindsFarAboveChanceAndResumesBitForBit) {
    test::TempDir dir;
    const auto d = make_dataset(dir, 4, 40);
    auto o       = separable_options(d, dir / "full" / "evaluator.pfb");
    const auto s = train_evaluator(o);
    ASSERT_EQ(s.quality.n_rows, 32);
    for (int k = 0; k < 3; ++k) {
        const double chance = (k + 1) / 32.0;
        EXPECT_GE(s.quality.r_precision[k], 3 * chance) << "top " << k + 1 << " (chance " << chance << ")";
    }
    EXPECT_LT(s.quality.matched_distance, 0.5 * s.quality.mismatched_distance);

    // The same training stopped right after a checkpoint in each stage (as a kill there would),
    // resumed each time: the same weights, bit for bit, in the evaluator and in the checkpoint.
    auto r                            = separable_options(d, dir / "resumed" / "evaluator.pfb");
    const std::pair<int, int> stops[] = {{0, 20}, {1, 200}};
    for (const auto& [stage, step] : stops) {
        int seen_stage = -1, seen_step = -1;
        r.after_checkpoint = [&, stage = stage, step = step](int at_stage, int at_step) {
            if (at_stage == stage && at_step == step) {
                seen_stage = at_stage;
                seen_step  = at_step;
                throw Stop{};
            }
        };
        EXPECT_THROW((void)train_evaluator(r), Stop);
        ASSERT_EQ(seen_stage, stage);
        ASSERT_EQ(seen_step, step);
        const auto ck =
            nlohmann::json::parse(io::BundleReader::open(evaluator_checkpoint_path(r.out)).json());
        EXPECT_EQ(ck["checkpoint"]["stage"], stage);
        EXPECT_EQ(ck["checkpoint"]["step"], step);
    }
    r.after_checkpoint = nullptr;
    const auto t       = train_evaluator(r);
    EXPECT_EQ(t.match_steps, 400);
    EXPECT_GT(expect_same_weights(o.out, r.out), 10);
    EXPECT_GT(expect_same_weights(evaluator_checkpoint_path(o.out), evaluator_checkpoint_path(r.out)), 10);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(t.quality.r_precision[k], s.quality.r_precision[k]);
    EXPECT_EQ(t.quality.matched_distance, s.quality.matched_distance);
}

}  // namespace
}  // namespace phasefusion::eval
