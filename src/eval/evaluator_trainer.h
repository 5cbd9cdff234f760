#pragma once

// Training our own Guo et al. 2022 text-motion matching evaluator (guo_evaluator.h) on a dataset
// folder, as the reference trains it (text-to-motion train_decomp_v3.py, then train_tex_mot_match.py):
//
//  (a) the movement autoencoder: MovementConvEncoder + MovementConvDecoder on random windows of
//      `movement_window` normalised frames, loss = L1(recon, x) + lambda_sparsity * mean|z| +
//      lambda_smooth * L1(z[1:], z[:-1]) (DecompTrainerV3), Adam lr;
//  (b) movement encoder frozen (eval, detached), text and motion encoders with the contrastive loss
//      of TextMotionMatchTrainer: positives the batch's matching (text, motion) pairs, negatives the
//      motions shifted by a random offset in [1, B-1] (the reference draws [0, B-2], whose 0 makes
//      positives "negatives"; we skip that), d the euclidean distance, loss = mean((1-y) d^2 +
//      y clamp(margin - d, 0)^2) over both sets, margin 10, Adam lr. Motions are random crops as
//      Text2MotionDatasetV2 makes them: a multiple of unit_length (one unit shorter a third of the
//      time), at most max_motion_length, zero padded; captions one of the clip's at random.
//
// The train split trains, the val split selects: the stage's best validation loss is kept, and in
// stage (b) each improvement is written to OUT at once (a valid evaluator file, the best so far).
// OUT.checkpoint.pfb holds the current weights, Adam moments, stage, step and log, written
// atomically every checkpoint_every steps; a killed run resumes from it. At the end the best model
// is measured on the test split (evaluator_quality) and the result stored under "quality" in OUT.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "eval/guo_evaluator_config.h"

namespace phasefusion::data {
class DatasetDir;
}

namespace phasefusion::eval {

class GuoEvaluator;

struct EvaluatorTrainConfig {
    GuoEvaluatorConfig evaluator;     // JSON key "evaluator" (an object, read strictly)
    std::string word_vectors;         // wink-embeddings JSON; "" = text::default_word_vectors_file()
    int vocab_top            = 5000;  // the most frequent words of the vectors file, besides the captions'
    int seed                 = 0;
    int threads              = 0;    // 0: all cores
    double time_budget_s     = 0;    // both stages together; 0: no limit
    double movement_fraction = 0.3;  // share of the time budget for stage (a)
    int movement_steps       = 20000;
    int match_steps          = 100000;
    int movement_batch       = 128;
    int movement_window      = 24;  // frames, a multiple of unit_length (the reference's window_size)
    int batch_size           = 32;  // stage (b)
    double lr                = 1e-4;
    double lambda_sparsity   = 0.001;
    double lambda_smooth     = 0.001;
    double margin            = 10.0;
    int min_motion_length    = 40;  // frames; shorter captioned ranges are skipped (t2m: 40, kit: 24)
    int validate_every       = 200;
    int checkpoint_every     = 200;

    void validate(const std::string& source = "config") const;
    std::string to_json() const;
    static EvaluatorTrainConfig from_json(const std::string& text, const std::string& source);
};

struct EvaluatorTrainOptions {
    std::filesystem::path data_dir, out;
    EvaluatorTrainConfig config;
    std::string train_split = "train", val_split = "val", test_split = "test";
    bool restart = false;
    bool quiet   = false;
    // Called after each checkpoint write with its stage (0 movement, 1 match, 2 done) and step. For
    // tests: an exception thrown here stops the run as a kill right after that write would.
    std::function<void(int stage, int step)> after_checkpoint;
};

// R-precision (top 1, 2, 3) of real motion against its captions in batches of `batch_size`
// (drop_last), as evaluate_matching_score computes it, and the same with the captions shuffled
// (chance: k / batch_size), plus mean matched and mismatched distances (MM-Dist and its
// off-diagonal counterpart).
struct EvaluatorQuality {
    std::array<double, 3> r_precision{}, r_precision_shuffled{};
    double matched_distance = 0, mismatched_distance = 0;
    int n_rows = 0, n_pairs = 0;
    std::string to_json() const;
};

// One pair per clip of `split` (its first caption, and that caption's frame range), in an order
// shuffled by `seed`.
EvaluatorQuality evaluator_quality(const GuoEvaluator& evaluator, const data::DatasetDir& dir,
                                   const std::string& split, int batch_size = 32, uint64_t seed = 0);

struct EvaluatorTrainSummary {
    int movement_steps = 0, match_steps = 0;
    double seconds = 0, movement_val_loss = 0, match_val_loss = 0;
    int n_train_pairs = 0, n_val_pairs = 0, vocabulary_size = 0;
    EvaluatorQuality quality;
};

EvaluatorTrainSummary train_evaluator(const EvaluatorTrainOptions& options);

// OUT + ".checkpoint.pfb" beside it.
std::filesystem::path evaluator_checkpoint_path(const std::filesystem::path& out);

}  // namespace phasefusion::eval
