#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "diffusion/clip_source.h"
#include "diffusion/diffusion_config.h"
#include "train/rank_launcher.h"

namespace phasefusion::diffusion {

// MODEL_DIR holds pae.pfb (the frozen PAE, read only), and the trainer writes diffusion.pfb (the
// model: config, X statistics, vocabulary, weights), diffusion_checkpoint.pfb (the same plus the
// optimiser state and step, written atomically every checkpoint_every steps) and
// diffusion_log.jsonl (one JSON line per validation: step, seconds, train and val loss, lr).
struct DiffusionTrainOptions {
    std::filesystem::path data_dir, model_dir;
    DiffusionConfig config;
    ClipSource clip;  // text_encoder "clip": the archive and vocabulary
    std::string train_split = "train", val_split = "val";
    bool restart = false;  // ignore an existing checkpoint
    bool quiet   = false;
    // Data parallel (docs/distributed-training.md): this process is one of ranks->world_size ranks;
    // config.batch_size is the global batch, of which each rank computes a fixed contiguous slice.
    // Only rank 0 writes files and shows progress. Unset: one process.
    std::optional<train::RankEnvironment> ranks;
    double dist_timeout_s = 60;  // every collective (and the rendezvous) fails after this long
};

struct DiffusionTrainSummary {
    int steps = 0, resumed_from = 0;
    double seconds = 0, train_loss = 0, val_loss = 0;
    int n_train_samples = 0, n_val_samples = 0, vocabulary_size = 0;
    long long n_parameters = 0;
    // Data parallel: the ranks, and this rank's gradient all-reduce (bytes it sends per step, seconds
    // spent in it over the run, buckets per step).
    int world_size = 1, rank = 0, allreduce_buckets = 0;
    double allreduce_bytes_per_step = 0, allreduce_seconds = 0;
};

// Trains (or resumes) and writes diffusion.pfb. Deterministic: batches, steps, noise, condition
// drops and dropout come from generators seeded by (seed, step), so a resumed run continues
// exactly where the killed one stood (same threads, same build).
DiffusionTrainSummary train_diffusion(const DiffusionTrainOptions& options);

constexpr const char* kDiffusionCheckpointFile = "diffusion_checkpoint.pfb";
constexpr const char* kDiffusionLogFile        = "diffusion_log.jsonl";

}  // namespace phasefusion::diffusion
