#pragma once

#include <torch/torch.h>

#include "phase/pae_batch.h"
#include "phase/pae_config.h"

namespace phasefusion::phase {

// Phase parameters of M phases: amplitude >= 0 (softplus), phase in cycles (atan2 of two outputs,
// so it is bounded and has no seam for the optimiser), offset unbounded.
struct PhaseParamsTensor {
    torch::Tensor amplitude, phase, offset;  // [B, M] each
};

// Paper 3.2: encoder E (input conv, 4-layer MLP) over the primary segment, phase signal S on the
// whole window (eq. 2 on [ts, te], eq. 3 ramps outside), 1-D conv decoder D back to features.
class PeriodicPAEImpl : public MotionAutoencoderImpl {
  public:
    PeriodicPAEImpl(const PAEConfig& config, int feature_dim);

    PhaseParamsTensor encode(const torch::Tensor& encoder_input);  // [B, D, L] -> [B, M] x 3
    // S [B, C, T]; C = 2M (sin, cos interleaved per phase) or M.
    torch::Tensor signal(const PhaseParamsTensor& params, const torch::Tensor& k,
                         const torch::Tensor& periodic);
    torch::Tensor decode(const torch::Tensor& signal);  // [B, C, T] -> [B, T, D]
    torch::Tensor reconstruct(const PAEBatch& batch) override;

  private:
    PAEConfig config_;
    torch::Tensor frequencies_;  // [M] buffer
    torch::nn::Conv1d input_conv_{nullptr};
    torch::nn::Sequential mlp_{nullptr};
    torch::nn::Sequential decoder_{nullptr};
};
TORCH_MODULE(PeriodicPAE);

// Starke et al. 2022 (DeepPhase) as the table-2 baseline: conv encoder to a latent of P channels
// over the (fixed-length) window, per channel an FFT gives frequency, amplitude and offset and a
// linear layer the phase shift; each channel is replaced by its sinusoid and a conv decoder maps
// back to features. Windows shorter than window_frames are padded by repeating their last frame.
class DeepPhaseAEImpl : public MotionAutoencoderImpl {
  public:
    DeepPhaseAEImpl(const PAEConfig& config, int feature_dim);
    torch::Tensor reconstruct(const PAEBatch& batch) override;
    // The conv latent, one P-vector per frame: [B, D, T] -> [B, P, T] (the supplement's d_i).
    torch::Tensor latent(const torch::Tensor& x) { return encoder_->forward(x); }

  private:
    PAEConfig config_;
    torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};
    torch::nn::Linear phase_{nullptr};
};
TORCH_MODULE(DeepPhaseAE);

// Builds the model of config.kind.
std::shared_ptr<MotionAutoencoderImpl> make_autoencoder(const PAEConfig& config, int feature_dim);

}  // namespace phasefusion::phase
