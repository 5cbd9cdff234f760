#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "phase/pae_config.h"
#include "train/rank_launcher.h"

namespace phasefusion::phase {

// MODEL_DIR holds pae.pfb (the trained autoencoder: config, Mean/Std, weights, in one bundle),
// checkpoint.pfb (the same plus optimiser state and the step, written atomically every
// checkpoint_every steps) and train_log.jsonl (one line per validation: step, seconds, losses).
struct PAETrainOptions {
    std::filesystem::path data_dir, model_dir;
    PAEConfig config;
    std::string train_split = "train", val_split = "val";
    bool restart = false;  // ignore an existing checkpoint
    bool quiet   = false;
    // Data parallel (docs/distributed-training.md): this process is one of ranks->world_size ranks;
    // config.batch_size is the global batch, of which each rank computes a fixed contiguous slice.
    // Only rank 0 writes files and shows progress. Unset: one process.
    std::optional<train::RankEnvironment> ranks;
    double dist_timeout_s = 60;  // every collective (and the rendezvous) fails after this long
};

struct PAETrainSummary {
    int steps = 0, resumed_from = 0;
    double seconds = 0, train_loss = 0, val_loss = 0;
    int n_train_windows = 0, n_val_windows = 0;
    // Data parallel: the ranks, and this rank's gradient all-reduce (bytes it sends per step, seconds
    // spent in it over the run, buckets per step).
    int world_size = 1, rank = 0, allreduce_buckets = 0;
    double allreduce_bytes_per_step = 0, allreduce_seconds = 0;
};

// Trains (or resumes) and writes pae.pfb. Deterministic: batches come from an RNG seeded by
// (seed, step), so a resumed run continues exactly where the killed one stood.
PAETrainSummary train_pae(const PAETrainOptions& options);

struct ReconReport {
    int clips              = 0;
    long long frames       = 0;
    double mpjpe_mm        = 0;  // root-relative, heading frame
    double global_mpjpe_mm = 0;  // recovered trajectories, per window
    double feature_mse     = 0;  // normalised features
    // Root-relative mm on the frames inside the primary segment (eq. 2) and on the lead-in and
    // lead-out ramps (eq. 3), which carry no information of their own.
    double mpjpe_periodic_mm = 0, mpjpe_ramp_mm = 0;
    double periodic_fraction = 0;                       // of all frames
    std::vector<std::pair<std::string, double>> worst;  // clip, root-relative mm
};

// Reconstruction error of a trained model on a split (windows as in training, each with the best
// primary segment of its pool).
ReconReport evaluate_pae(const std::filesystem::path& model_dir, const std::filesystem::path& data_dir,
                         const std::string& split, int n_worst = 5);

// Per-frame embeddings d_i of a clip (supplement 1) from a trained autoencoder: the DeepPhase
// model's conv latent at each frame, or, for our PAE, the phase parameters (a sin 2pi p,
// a cos 2pi p, o) of a window of `half_window` frames either side of each frame (clamped at the
// ends). `features` are not normalised; the model's own Mean/Std are used. Returns [T, dim].
std::vector<double> model_frame_embedding(const std::filesystem::path& model,
                                          const std::vector<float>& features, int n_frames, int feature_dim,
                                          int& dim, int half_window = 15);

}  // namespace phasefusion::phase
