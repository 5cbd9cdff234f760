#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "diffusion/diffusion_model.h"
#include "diffusion/samplers.h"
#include "motion/feature_frames.h"
#include "phase/phase_codec.h"

namespace phasefusion::model {

using diffusion::ClipSource;
using diffusion::DiffusionModel;
using diffusion::SamplerOptions;

// Text (and optionally a start pose) -> raw 263-d features (paper 3.4): sample X with the
// diffusion model, evaluate the phase signal on the motion circle for any number of frames
// (PhaseCodec::looped_time: k = t / period) and decode with the frozen PAE decoder.
struct MotionRequest {
    std::vector<std::string> captions;
    // One raw feature frame [D] per caption, or empty for the paper's empty pose (all or none).
    std::vector<std::vector<float>> start_poses;
    int n_frames         = 120;
    double period_frames = 0;  // one period of the signal in frames; 0: the model's mean te - ts
    SamplerOptions sampler;
};

// The loop period used when a request gives none: the model's mean te - ts, or 40 frames for models
// that predate that field.
double default_period_frames(const DiffusionModel& model);

class MotionGenerator {
  public:
    // MODEL_DIR with pae.pfb and diffusion.pfb.
    static MotionGenerator load(const std::filesystem::path& model_dir, const ClipSource& clip = {});
    MotionGenerator(DiffusionModel model, phase::PhaseCodec codec);

    // One clip [n_frames, D] of raw (de-normalised) features per caption.
    std::vector<motion::FeatureFrames> generate(const MotionRequest& request) const;
    // X [B, 3, M] -> raw features, B clips of n_frames.
    std::vector<motion::FeatureFrames> decode(const torch::Tensor& X, int n_frames,
                                              double period_frames) const;
    // X [B, 3, M] -> raw features over any time grid: k, periodic [1, T] (compose/time_grid.h).
    std::vector<motion::FeatureFrames> decode_grid(const torch::Tensor& X, const torch::Tensor& k,
                                                   const torch::Tensor& periodic) const;
    // The sampled phase parameters X [B, 3, M] alone.
    torch::Tensor sample_phase_params(const MotionRequest& request) const;

    const DiffusionModel& model() const { return model_; }
    const phase::PhaseCodec& codec() const { return codec_; }

  private:
    DiffusionModel model_;
    phase::PhaseCodec codec_;
};

}  // namespace phasefusion::model
