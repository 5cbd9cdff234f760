#pragma once

#include <torch/types.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "diffusion/ddim_timesteps.h"
#include "diffusion/guidance.h"
#include "diffusion/noise_schedule.h"

namespace phasefusion::diffusion {

// The reverse process with an X^0-predicting network (Ramesh et al. 2022; MDM), as
// improved-diffusion samples it: no clipping of X^0, DDPM with the "fixed small" variance.
// Every sampler draws X^N and all later noise from one infer::NormalRng seeded with `seed`, in a
// fixed order, so the same seed, threads and build give the same bytes, and the torch-free sampler
// (infer/phase_sampler.h) draws the same noise.

enum class SamplerKind { DDPM, DDIM };

struct SamplerOptions {
    SamplerKind kind = SamplerKind::DDIM;
    int steps        = 50;  // DDIM: number of denoising calls (<= the schedule's steps); DDPM: all
    double eta       = 0;   // DDIM: 0 deterministic, 1 the DDPM posterior variance
    uint64_t seed    = 0;
    GuidanceOptions guidance;
    std::function<void()> on_step;  // called after every denoising step (progress bars)
};

// One DDPM step n -> n - 1 (n = 0 returns the posterior mean, no noise). x_n, x0, noise [B, ...].
torch::Tensor ddpm_step(const NoiseSchedule& schedule, const torch::Tensor& x_n, const torch::Tensor& x0,
                        int n, const torch::Tensor& noise);
// One DDIM step from step n to step n_prev (-1: to X^0). eta as in Song et al. 2021.
torch::Tensor ddim_step(const NoiseSchedule& schedule, const torch::Tensor& x_n, const torch::Tensor& x0,
                        int n, int n_prev, double eta, const torch::Tensor& noise);

// X^0 [shape] from X^N ~ N(0, I), conditioned on `cond` (batch shape[0]) with guidance.
torch::Tensor sample(const NoiseSchedule& schedule, const X0Predictor& predict, const Condition& cond,
                     const std::vector<int64_t>& shape, const SamplerOptions& options);

}  // namespace phasefusion::diffusion
