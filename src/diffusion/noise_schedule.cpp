#include "diffusion/noise_schedule.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::diffusion {
namespace {

std::vector<double> make_betas(ScheduleKind kind, int n) {
    PF_EXPECT_INPUT(n >= 2, (Where{"", 0, "config.diffusion_steps"}), "need at least 2 steps, got {}", n);
    std::vector<double> betas(n);
    if (kind == ScheduleKind::Linear) {
        // improved-diffusion's get_named_beta_schedule("linear"): Ho et al.'s range for 1000 steps,
        // scaled so other step counts keep the same total noise.
        const double scale = 1000.0 / n, lo = scale * 1e-4, hi = scale * 0.02;
        for (int i = 0; i < n; ++i) betas[i] = lo + (hi - lo) * i / (n - 1);
    } else {
        // betas_for_alpha_bar with max_beta 0.999: the clip keeps the last step finite.
        for (int i = 0; i < n; ++i)
            betas[i] = std::min(1.0 - cosine_alpha_bar(static_cast<double>(i + 1) / n) /
                                          cosine_alpha_bar(static_cast<double>(i) / n),
                                0.999);
    }
    return betas;
}

}  // namespace

double cosine_alpha_bar(double u, double s) {
    double c = std::cos((u + s) / (1 + s) * M_PI / 2);
    return c * c;
}

NoiseSchedule::NoiseSchedule(ScheduleKind kind, int n_steps) : NoiseSchedule(make_betas(kind, n_steps)) {}

NoiseSchedule::NoiseSchedule(std::vector<double> betas) : betas_(std::move(betas)) {
    const size_t n = betas_.size();
    PF_EXPECT_INPUT(n >= 2, (Where{"", 0, "betas"}), "need at least 2 steps");
    for (double b : betas_)
        PF_EXPECT_INPUT(b > 0 && b < 1, (Where{"", 0, "betas"}), "beta {} not in (0, 1)", b);
    alphas_cumprod_.resize(n);
    alphas_cumprod_prev_.resize(n);
    posterior_variance_.resize(n);
    posterior_log_variance_.resize(n);
    posterior_coef1_.resize(n);
    posterior_coef2_.resize(n);
    double prod = 1;
    for (size_t i = 0; i < n; ++i) {
        alphas_cumprod_prev_[i] = prod;
        prod *= 1 - betas_[i];
        alphas_cumprod_[i] = prod;
    }
    for (size_t i = 0; i < n; ++i) {
        const double ab = alphas_cumprod_[i], ab_prev = alphas_cumprod_prev_[i], beta = betas_[i];
        posterior_variance_[i] = beta * (1 - ab_prev) / (1 - ab);
        posterior_coef1_[i]    = beta * std::sqrt(ab_prev) / (1 - ab);
        posterior_coef2_[i]    = (1 - ab_prev) * std::sqrt(1 - beta) / (1 - ab);
    }
    for (size_t i = 0; i < n; ++i)
        posterior_log_variance_[i] = std::log(i == 0 ? posterior_variance_[1] : posterior_variance_[i]);
}

torch::Tensor NoiseSchedule::gather(const std::vector<double>& values, const torch::Tensor& n,
                                    const torch::Tensor& like) {
    auto table = torch::tensor(values, torch::kDouble);
    auto idx   = n.to(torch::kLong).reshape({-1});
    PF_CHECK(idx.numel() == like.size(0), "one step per batch row");
    PF_CHECK(idx.numel() == 0 || (idx.min().item<int64_t>() >= 0 &&
                                  idx.max().item<int64_t>() < static_cast<int64_t>(values.size())),
             "step out of range");
    std::vector<int64_t> shape(like.dim(), 1);
    shape[0] = idx.numel();
    return table.index_select(0, idx).to(like.scalar_type()).reshape(shape);
}

torch::Tensor NoiseSchedule::q_sample(const torch::Tensor& x0, const torch::Tensor& n,
                                      const torch::Tensor& noise) const {
    std::vector<double> a(alphas_cumprod_.size()), b(alphas_cumprod_.size());
    for (size_t i = 0; i < a.size(); ++i) {
        a[i] = std::sqrt(alphas_cumprod_[i]);
        b[i] = std::sqrt(1 - alphas_cumprod_[i]);
    }
    return gather(a, n, x0) * x0 + gather(b, n, x0) * noise;
}

NoiseSchedule::Posterior NoiseSchedule::q_posterior(const torch::Tensor& x0, const torch::Tensor& x_n,
                                                    const torch::Tensor& n) const {
    return {gather(posterior_coef1_, n, x0) * x0 + gather(posterior_coef2_, n, x0) * x_n,
            gather(posterior_log_variance_, n, x0)};
}

}  // namespace phasefusion::diffusion
