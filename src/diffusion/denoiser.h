#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/transformer.h>

#include "diffusion/diffusion_config.h"
#include "diffusion/guidance.h"

namespace phasefusion::diffusion {

// The denoiser T(j, c, n, X^n) of paper 3.3, predicting X^0 (Ramesh et al. 2022; MDM).
//
// Tokens: [step, text, pose, latent row 0, latent row 1, latent row 2], 6 in all, each d_model wide,
// plus a learned position embedding per token, through a transformer encoder (GELU, post-norm, as
// MDM's). The latent is the normalised [B, 3, M] (see phase_latent.h) and each of its 3 rows is
// one token (a shared Linear M -> d_model in, d_model -> M out). We chose 3 row tokens over M
// per-phase tokens because (1) the paper's latent is "3 x 128" and its fixed-size-latent speed
// claim (supplement 4) needs a short sequence, (2) attention over 6 tokens is nearly free while
// 131 tokens made a training step of the paper stack take ~6 s here (DESIGN.md), and (3) the
// 128 phases are not a sequence (no order to exploit); a row token sees every phase at once.
//
// Step: sinusoidal embedding of n, then Linear-SiLU-Linear (MDM's TimestepEmbedder). Text: a
// Linear of the text feature. Pose: a Linear of the normalised 263-d pose. A row whose keep flag
// is false gets a learned null embedding in place of its text (pose) token: learned rather than
// zeros so "no condition" is a point the network can place where it wants, not the pose of the
// mean character.
class DenoiserImpl : public torch::nn::Module {
  public:
    DenoiserImpl(const DiffusionConfig& config, int n_phases, int text_dim, int pose_dim);

    // x_n [B, 3, M], n [B] int64, c.text [B, text_dim], c.pose [B, pose_dim] -> X^0 [B, 3, M].
    torch::Tensor forward(const torch::Tensor& x_n, const torch::Tensor& n, const Condition& c);

    int n_phases() const { return n_phases_; }
    int text_dim() const { return text_dim_; }
    int pose_dim() const { return pose_dim_; }

  private:
    int d_model_, n_phases_, text_dim_, pose_dim_;
    torch::nn::Sequential step_mlp_{nullptr};
    torch::nn::Linear text_in_{nullptr}, pose_in_{nullptr}, latent_in_{nullptr}, latent_out_{nullptr};
    torch::Tensor null_text_, null_pose_, positions_;  // [d], [d], [6, d]
    torch::nn::TransformerEncoder encoder_{nullptr};
};
TORCH_MODULE(Denoiser);

// [B] steps -> [B, dim] sinusoidal embedding (the transformer's, as MDM's PositionalEncoding).
torch::Tensor step_embedding(const torch::Tensor& n, int dim);

}  // namespace phasefusion::diffusion
