#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "phase/pae_config.h"
#include "phase/pae_model.h"
#include "phase/pae_model_file.h"

namespace phasefusion::phase {

// A trained periodic PAE (MODEL_DIR/pae.pfb) as the diffusion model sees it: primary segments in,
// phase parameters X out, and X back to motion for any number of frames. The weights are frozen
// (requires_grad off, eval mode); decode stays differentiable in X for the diffusion motion loss.
class PhaseCodec {
  public:
    // A model directory (reads pae.pfb) or a .pfb file; refuses a DeepPhase model.
    static PhaseCodec load(const std::filesystem::path& model);
    // A loaded PAE file (decoder-only ones too: encode() is then meaningless). `source` names it.
    static PhaseCodec from_file(PAEModelFile file, const std::string& source);

    const PAEConfig& config() const { return config_; }
    int n_phases() const { return config_.n_phases; }
    int feature_dim() const { return static_cast<int>(mean_.size()); }
    const std::vector<float>& mean() const { return mean_; }  // [D] the PAE's training statistics
    const std::vector<float>& std() const { return std_; }    // [D]

    // X [B, 3, M] (amplitude >= 0, phase in cycles, offset) from normalised primary segments
    // resampled to config().encoder_frames: encoder_input [B, D, L] as PAEBatch holds it.
    torch::Tensor encode(const torch::Tensor& encoder_input) const;
    // Normalised features [B, T, D] from X [B, 3, M], time control k [B, T] and periodic [B, T]
    // (bool), eq. 2 where periodic, eq. 3 elsewhere.
    torch::Tensor decode(const torch::Tensor& X, const torch::Tensor& k, const torch::Tensor& periodic) const;
    // decode() in its two halves, for composition: the phase signal S [B, C, T] of X at k, and the
    // decoder on any signal (blends of several X's signals) -> normalised features [B, T, D].
    torch::Tensor signal(const torch::Tensor& X, const torch::Tensor& k, const torch::Tensor& periodic) const;
    torch::Tensor decode_signal(const torch::Tensor& signal) const;
    // Generation: T frames that all lie on the motion circle, k = t / period_frames for t = 0..T-1,
    // so one period of the signal spans period_frames frames (the paper's te - ts). k, periodic [1, T].
    static std::pair<torch::Tensor, torch::Tensor> looped_time(int n_frames, double period_frames);

  private:
    PAEConfig config_;
    std::vector<float> mean_, std_;
    std::shared_ptr<PeriodicPAEImpl> model_;
};

}  // namespace phasefusion::phase
