#include "diffusion/denoiser.h"

#include <torch/torch.h>

#include <cmath>

#include "core/error.h"

namespace phasefusion::diffusion {

namespace nn = torch::nn;

torch::Tensor step_embedding(const torch::Tensor& n, int dim) {
    const int half = dim / 2;
    auto freqs = torch::exp(-std::log(10000.0) * torch::arange(half, torch::kFloat) * 2.0 / dim);  // [half]
    auto args  = n.to(torch::kFloat).unsqueeze(1) * freqs.unsqueeze(0);  // [B, half]
    auto e     = torch::cat({torch::sin(args), torch::cos(args)}, 1);
    if (e.size(1) < dim) e = torch::cat({e, torch::zeros({e.size(0), dim - e.size(1)})}, 1);
    return e;  // [B, dim]
}

DenoiserImpl::DenoiserImpl(const DiffusionConfig& c, int n_phases, int text_dim, int pose_dim)
    : d_model_(c.d_model), n_phases_(n_phases), text_dim_(text_dim), pose_dim_(pose_dim) {
    const int d = c.d_model;
    step_mlp_   = register_module("step_mlp", nn::Sequential(nn::Linear(d, d), nn::SiLU(), nn::Linear(d, d)));
    text_in_    = register_module("text_in", nn::Linear(text_dim, d));
    pose_in_    = register_module("pose_in", nn::Linear(pose_dim, d));
    latent_in_  = register_module("latent_in", nn::Linear(n_phases, d));
    latent_out_ = register_module("latent_out", nn::Linear(d, n_phases));
    null_text_  = register_parameter("null_text", torch::randn({d}) * 0.02);
    null_pose_  = register_parameter("null_pose", torch::randn({d}) * 0.02);
    positions_  = register_parameter("positions", torch::randn({6, d}) * 0.02);
    auto layer  = nn::TransformerEncoderLayer(nn::TransformerEncoderLayerOptions(d, c.n_heads)
                                                  .dim_feedforward(c.ff_dim)
                                                  .dropout(c.dropout)
                                                  .activation(torch::kGELU));
    encoder_ =
        register_module("encoder", nn::TransformerEncoder(nn::TransformerEncoderOptions(layer, c.n_layers)));
}

torch::Tensor DenoiserImpl::forward(const torch::Tensor& x_n, const torch::Tensor& n, const Condition& c) {
    PF_CHECK(x_n.dim() == 3 && x_n.size(1) == 3 && x_n.size(2) == n_phases_, "latent must be [B, 3, {}]",
             n_phases_);
    const int64_t B = x_n.size(0);
    PF_CHECK(c.text.size(0) == B && c.pose.size(0) == B && n.size(0) == B, "one condition per row");
    auto step   = step_mlp_->forward(step_embedding(n, d_model_));  // [B, d]
    auto keep_t = c.keep_text.to(torch::kFloat).unsqueeze(1),
         keep_p = c.keep_pose.to(torch::kFloat).unsqueeze(1);
    // Null rows get exactly the null embedding (a blend by 0/1 keeps one batched code path).
    auto text = keep_t * text_in_->forward(c.text) + (1 - keep_t) * null_text_.unsqueeze(0);     // [B, d]
    auto pose = keep_p * pose_in_->forward(c.pose) + (1 - keep_p) * null_pose_.unsqueeze(0);     // [B, d]
    auto rows = latent_in_->forward(x_n);                                                        // [B, 3, d]
    auto seq  = torch::cat({step.unsqueeze(1), text.unsqueeze(1), pose.unsqueeze(1), rows}, 1);  // [B, 6, d]
    seq       = seq + positions_.unsqueeze(0);
    auto out  = encoder_->forward(seq.transpose(0, 1)).transpose(0, 1);  // [B, 6, d]
    return latent_out_->forward(out.slice(1, 3, 6));                     // [B, 3, M]
}

}  // namespace phasefusion::diffusion
