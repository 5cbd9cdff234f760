#pragma once

#include <torch/torch.h>

namespace phasefusion::phase {

// A batch of training or evaluation windows, padded to the longest one.
struct PAEBatch {
    torch::Tensor features;       // [B, T, D] normalised
    torch::Tensor raw_features;   // [B, T, D] not normalised (for joint losses and MPJPE)
    torch::Tensor mask;           // [B, T] 1 on real frames
    torch::Tensor encoder_input;  // [B, D, L] the primary segment resampled to L frames
    torch::Tensor k;              // [B, T] time control value per frame (eq. 2, 3)
    torch::Tensor periodic;       // [B, T] bool: frame lies in [ts, te]
    std::vector<int> lengths, ts, te;
};

// The shared face of our PAE and the DeepPhase baseline, so trainer and evaluation serve both.
class MotionAutoencoderImpl : public torch::nn::Module {
  public:
    // Reconstructed normalised features [B, T, D].
    virtual torch::Tensor reconstruct(const PAEBatch& batch) = 0;
};

}  // namespace phasefusion::phase
