#pragma once

#include <string>
#include <vector>

#include "diffusion/diffusion_config.h"
#include "infer/dense_ops.h"
#include "infer/transformer_layer.h"

namespace phasefusion::infer {

// The denoiser of diffusion/denoiser.h without libtorch: tokens [step, text, pose, 3 latent rows]
// plus positions through the post-norm transformer, the latent rows out through latent_out.
class Denoiser {
  public:
    // Entries PREFIX.* ("denoiser." in diffusion.pfb, "diffusion.denoiser." packed).
    static Denoiser read(const io::BundleReader& r, const std::string& prefix,
                         const diffusion::DiffusionConfig& config, int n_phases, int text_dim, int pose_dim);

    // One row's condition tokens [2, d]: text_in(text) or the null text embedding (text == nullptr),
    // pose_in(pose) or the null pose (pose == nullptr; pose normalised). Constant over the sampling
    // loop, so computed once.
    std::vector<float> condition_tokens(const float* text, const float* pose) const;
    // X^0 [R, 3, M] from x_n [R, 3, M] at step n; tokens [R, 2, d] from condition_tokens.
    void forward(const float* x_n, int rows, int n, const float* tokens, float* x0) const;

    int d_model() const { return d_; }
    int n_phases() const { return M_; }
    int n_layers() const { return static_cast<int>(layers_.size()); }

  private:
    int d_ = 0, M_ = 0;
    Linear step1_, step2_, text_in_, pose_in_, latent_in_, latent_out_;
    Weights null_text_, null_pose_, positions_;  // [d], [d], [6, d]
    std::vector<TransformerLayer> layers_;
};

// [dim] sinusoidal embedding of step n, computed in float as diffusion::step_embedding does.
std::vector<float> step_embedding(int n, int dim);

}  // namespace phasefusion::infer
