#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "diffusion/diffusion_config.h"
#include "infer/denoiser.h"

namespace phasefusion::infer {

// The noise schedule's coefficients (diffusion/noise_schedule.h computes the same table with
// libtorch beside it; tests/unit/infer checks that the two agree to the last bit).
struct ScheduleTable {
    std::vector<double> betas, alphas_cumprod, posterior_log_variance_clipped, posterior_mean_coef1,
        posterior_mean_coef2;
    static ScheduleTable make(diffusion::ScheduleKind kind, int n_steps);
    int n_steps() const { return static_cast<int>(betas.size()); }
};

// How one prompt is sampled (the torch samplers' SamplerOptions and GuidanceOptions in one).
struct SamplingOptions {
    bool ddpm         = false;  // else DDIM
    int steps         = 50;     // DDIM
    double eta        = 0;
    uint64_t seed     = 0;
    double guidance   = 2.5;  // 1: the conditional pass alone
    double pose_scale = -1;   // >= 0 and a pose: three passes (diffusion/guidance.h)
    std::function<void()> on_step;
};

// Classifier-free guided DDIM/DDPM for one prompt: text feature [C], optional normalised start
// pose [P] (nullptr: none), -> normalised Z [3, M]. The noise: X^N then one draw a step from
// NormalRng(seed), as diffusion::sample draws it, so both runtimes sample the same Z.
std::vector<float> sample_latent(const ScheduleTable& schedule, const Denoiser& denoiser, const float* text,
                                 const float* pose, const SamplingOptions& options);

// The guided X^0 of one step: rows [R, 3, M] of x_n repeated per pass; exposed for the tests.
std::vector<float> guided_x0(const Denoiser& denoiser, const std::vector<float>& x_n, int n,
                             const std::vector<float>& tokens, int passes, const SamplingOptions& options);

}  // namespace phasefusion::infer
