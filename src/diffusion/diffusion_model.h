#pragma once

#include <torch/nn/module.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "diffusion/clip_source.h"
#include "diffusion/denoiser.h"
#include "diffusion/diffusion_config.h"
#include "diffusion/noise_schedule.h"
#include "diffusion/phase_latent.h"
#include "diffusion/samplers.h"
#include "io/bundle_file.h"
#include "text/text_encoder.h"

namespace phasefusion::diffusion {

// MODEL_DIR/diffusion.pfb: one bundle with {"kind": "diffusion", "config", "n_phases", "pose_dim",
// "period_frames", "training"} as JSON and the entries
//   stats.latent_mean / stats.latent_std  [3, M]  Z statistics of the training set (phase_latent.h)
//   stats.motion_mean / stats.motion_std  [D]     the PAE's feature statistics (pose normalisation)
//   text.vocabulary                       U8      the built-in encoder's words, one a line
//   denoiser.*                                    the denoiser's parameters
//   text.*                                        the built-in text encoder's parameters
// and, in checkpoints, optimizer.<i>.exp_avg / exp_avg_sq. The PAE stays in MODEL_DIR/pae.pfb.
constexpr const char* kDiffusionModelFile = "diffusion.pfb";

// The trainable network: denoiser plus (when trainable) the text encoder, one module so that
// parameters() and the checkpoint cover both in a fixed order.
class DiffusionNetImpl : public torch::nn::Module {
  public:
    // timing_head: add the timing head over the text feature.
    DiffusionNetImpl(Denoiser denoiser, std::shared_ptr<text::TextEncoderImpl> text_encoder,
                     bool timing_head = false);
    // Text features [B, C] -> [B, 3] (log period, log(1 + lead-in), log(1 + lead-out)), frames.
    torch::Tensor timing_logits(const torch::Tensor& text_features);

    Denoiser denoiser;
    std::shared_ptr<text::TextEncoderImpl> text_encoder;
    torch::nn::Sequential timing{nullptr};  // empty unless the config has timing_head
};
TORCH_MODULE(DiffusionNet);

struct DiffusionModel {
    DiffusionConfig config;
    int n_phases = 0, pose_dim = 0;
    double period_frames = 0;  // mean te - ts of the training segments: the default loop period
    LatentStats stats;
    std::vector<float> motion_mean, motion_std;  // [D]
    std::string vocabulary;                      // builtin: serialized WordVocabulary
    ClipSource clip;                             // clip: where its weights are
    std::string text_identity;                   // clip: the weights' digest
    DiffusionNet net{nullptr};
    std::string training_json = "{}";

    NoiseSchedule schedule() const { return {config.schedule, config.diffusion_steps}; }
    // Normalised pose [B, D] from raw 263-d features [B, D].
    torch::Tensor normalize_pose(const torch::Tensor& raw) const;
    // The eval-mode network as the samplers see it (no grad).
    X0Predictor predictor() const;
    // PAE phase parameters X [B, 3, M] (a, p, o) for B captions; start_pose [B, D] normalised, or
    // undefined for the paper's empty pose.
    torch::Tensor sample_phase_params(const std::vector<std::string>& captions,
                                      const torch::Tensor& start_pose, const SamplerOptions& options) const;
    // Per caption, in frames: the period (te - ts), lead-in and lead-out the training windows of
    // such captions had. Without a timing head: period_frames and no ramps.
    struct Timing {
        double period = 0, lead_in = 0, lead_out = 0;
    };
    std::vector<Timing> predict_timing(const std::vector<std::string>& captions) const;
};

// The timing head's targets from frames [N, 3] (period, lead-in, lead-out) and back.
torch::Tensor timing_to_logits(const torch::Tensor& frames);
torch::Tensor timing_from_logits(const torch::Tensor& logits);

// A fresh model with seeded random weights (the trainer, tests, benchmarks). `vocabulary` is the
// serialized WordVocabulary for the built-in encoder.
DiffusionModel make_diffusion_model(const DiffusionConfig& config, int n_phases, int pose_dim,
                                    const std::string& vocabulary, const ClipSource& clip = {});

// A model directory (reads diffusion.pfb) or a bundle file. Errors name the file and entry. A CLIP
// model reads the archive recorded in the bundle unless `clip` names another copy of it.
DiffusionModel load_diffusion_model(const std::filesystem::path& model, const ClipSource& clip = {});
// From a bundle whose JSON document (or the part of it) `doc_json` describes a diffusion model
// and whose entries carry `prefix` ("" in diffusion.pfb).
DiffusionModel load_diffusion_model_from(const io::BundleReader& r, const std::string& doc_json,
                                         const std::string& prefix, const ClipSource& clip = {});
// Atomic; `extra` tensors (optimiser state) go in beside the weights.
void write_diffusion_model(const std::filesystem::path& path, const DiffusionModel& model,
                           const std::vector<std::pair<std::string, torch::Tensor>>& extra = {});
// Copies a bundle's weights (denoiser.*, text.*) into `model` (resume).
void load_diffusion_weights(const std::filesystem::path& path, DiffusionModel& model);

}  // namespace phasefusion::diffusion
