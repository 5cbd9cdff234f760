#include "infer/denoiser.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {

std::vector<float> step_embedding(int n, int dim) {
    const int half = dim / 2;
    std::vector<float> e(dim, 0.f);
    // The same float operations in the same order as the torch version, so that steps near 1000
    // (arguments near 1000 radians) agree to rounding.
    const float c = static_cast<float>(-std::log(10000.0));
    for (int i = 0; i < half; ++i) {
        const float f   = std::exp(static_cast<float>(i) * c * 2.0f / static_cast<float>(dim));
        const float arg = static_cast<float>(n) * f;
        e[i]            = std::sin(arg);
        e[half + i]     = std::cos(arg);
    }
    return e;
}

Denoiser Denoiser::read(const io::BundleReader& r, const std::string& p, const diffusion::DiffusionConfig& c,
                        int n_phases, int text_dim, int pose_dim) {
    Denoiser d;
    d.d_          = c.d_model;
    d.M_          = n_phases;
    const int D   = c.d_model;
    d.step1_      = Linear::read(r, p + "step_mlp.0", D, D);
    d.step2_      = Linear::read(r, p + "step_mlp.2", D, D);
    d.text_in_    = Linear::read(r, p + "text_in", text_dim, D);
    d.pose_in_    = Linear::read(r, p + "pose_in", pose_dim, D);
    d.latent_in_  = Linear::read(r, p + "latent_in", n_phases, D);
    d.latent_out_ = Linear::read(r, p + "latent_out", D, n_phases);
    d.null_text_  = read_weights(r, p + "null_text", {D});
    d.null_pose_  = read_weights(r, p + "null_pose", {D});
    d.positions_  = read_weights(r, p + "positions", {6, D});
    for (int i = 0; i < c.n_layers; ++i)
        d.layers_.push_back(
            TransformerLayer::read(r, p + "encoder.layers." + std::to_string(i) + ".", D, c.n_heads));
    return d;
}

std::vector<float> Denoiser::condition_tokens(const float* text, const float* pose) const {
    std::vector<float> t(2 * static_cast<size_t>(d_));
    if (text)
        text_in_.forward(text, 1, t.data());
    else
        std::copy(null_text_.begin(), null_text_.end(), t.begin());
    if (pose)
        pose_in_.forward(pose, 1, t.data() + d_);
    else
        std::copy(null_pose_.begin(), null_pose_.end(), t.begin() + d_);
    return t;
}

void Denoiser::forward(const float* x_n, int R, int n, const float* tokens, float* x0) const {
    const int D          = d_;
    std::vector<float> e = step_embedding(n, D), h(D), step(D);
    step1_.forward(e.data(), 1, h.data());
    silu_inplace(h.data(), h.size());
    step2_.forward(h.data(), 1, step.data());
    std::vector<float> seq(static_cast<size_t>(R) * 6 * D), rows(static_cast<size_t>(R) * 3 * D);
    latent_in_.forward(x_n, 3 * R, rows.data());
    for (int b = 0; b < R; ++b) {
        float* s = &seq[static_cast<size_t>(b) * 6 * D];
        std::copy(step.begin(), step.end(), s);
        std::copy(tokens + static_cast<size_t>(b) * 2 * D, tokens + static_cast<size_t>(b + 1) * 2 * D,
                  s + D);
        std::copy(&rows[static_cast<size_t>(b) * 3 * D], &rows[static_cast<size_t>(b + 1) * 3 * D],
                  s + 3 * D);
        for (int i = 0; i < 6 * D; ++i) s[i] += positions_[i];
    }
    for (const auto& layer : layers_) layer.forward(seq.data(), R, 6);
    std::vector<float> out_rows(static_cast<size_t>(R) * 3 * D);
    for (int b = 0; b < R; ++b)
        std::copy(&seq[(static_cast<size_t>(b) * 6 + 3) * D], &seq[(static_cast<size_t>(b) * 6 + 6) * D],
                  &out_rows[static_cast<size_t>(b) * 3 * D]);
    latent_out_.forward(out_rows.data(), 3 * R, x0);
}

}  // namespace phasefusion::infer
