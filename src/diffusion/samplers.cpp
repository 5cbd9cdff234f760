#include "diffusion/samplers.h"

#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "infer/normal_rng.h"

namespace phasefusion::diffusion {

torch::Tensor ddpm_step(const NoiseSchedule& s, const torch::Tensor& x_n, const torch::Tensor& x0, int n,
                        const torch::Tensor& noise) {
    const double c1 = s.posterior_mean_coef1()[n], c2 = s.posterior_mean_coef2()[n];
    auto mean = c1 * x0 + c2 * x_n;
    if (n == 0) return mean;
    return mean + std::exp(0.5 * s.posterior_log_variance_clipped()[n]) * noise;
}

torch::Tensor ddim_step(const NoiseSchedule& s, const torch::Tensor& x_n, const torch::Tensor& x0, int n,
                        int n_prev, double eta, const torch::Tensor& noise) {
    const double ab = s.alphas_cumprod()[n], ab_prev = n_prev >= 0 ? s.alphas_cumprod()[n_prev] : 1.0;
    // The noise the prediction implies (improved-diffusion's _predict_eps_from_xstart).
    auto eps           = (std::sqrt(1 / ab) * x_n - x0) / std::sqrt(1 / ab - 1);
    const double sigma = eta * std::sqrt((1 - ab_prev) / (1 - ab)) * std::sqrt(1 - ab / ab_prev);
    auto mean = std::sqrt(ab_prev) * x0 + std::sqrt(std::max(0.0, 1 - ab_prev - sigma * sigma)) * eps;
    if (n_prev < 0 || sigma == 0) return mean;
    return mean + sigma * noise;
}

torch::Tensor sample(const NoiseSchedule& schedule, const X0Predictor& predict, const Condition& cond,
                     const std::vector<int64_t>& shape, const SamplerOptions& o) {
    PF_CHECK(!shape.empty() && shape[0] == cond.batch(), "one condition row per sample");
    torch::NoGradGuard no_grad;
    // The torch-free runtime's generator (infer/normal_rng.h), not at::randn: one seed, one motion.
    infer::NormalRng rng(o.seed);
    auto randn = [&] {
        auto t = torch::empty(shape, torch::kFloat);
        rng.fill(t.data_ptr<float>(), static_cast<size_t>(t.numel()));
        return t;
    };
    auto x           = randn();  // X^N
    auto step_tensor = [&](int n) { return torch::full({shape[0]}, n, torch::kLong); };
    if (o.kind == SamplerKind::DDPM) {
        for (int n = schedule.n_steps() - 1; n >= 0; --n) {
            auto x0    = guided_x0(predict, x, step_tensor(n), cond, o.guidance);
            auto noise = randn();
            x          = ddpm_step(schedule, x, x0, n, noise);
            if (o.on_step) o.on_step();
        }
        return x;
    }
    auto steps = ddim_timesteps(schedule.n_steps(), o.steps);
    for (size_t i = 0; i < steps.size(); ++i) {
        const int n = steps[i], n_prev = i + 1 < steps.size() ? steps[i + 1] : -1;
        auto x0 = guided_x0(predict, x, step_tensor(n), cond, o.guidance);
        // Drawn every step, used or not (eta = 0), so eta changes values, not the stream.
        auto noise = randn();
        x          = ddim_step(schedule, x, x0, n, n_prev, o.eta, noise);
        if (o.on_step) o.on_step();
    }
    return x;
}

}  // namespace phasefusion::diffusion
