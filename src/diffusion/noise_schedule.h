#pragma once

#include <torch/types.h>

#include <vector>

#include "diffusion/diffusion_config.h"

namespace phasefusion::diffusion {

// alpha_bar(u) of Nichol & Dhariwal's cosine schedule at u = n / N in [0, 1], offset s = 0.008.
double cosine_alpha_bar(double u, double s = 0.008);

// The forward process of eq. 5-6 and the coefficients the samplers need, in double precision
// (improved-diffusion / MDM's GaussianDiffusion). Step index n runs 0..N-1; index n is the paper's
// step n + 1, so alphas_cumprod()[0] = 1 - betas[0] (close to 1) and alphas_cumprod()[N-1] is close
// to 0. Immutable after construction: const use from several threads is safe.
class NoiseSchedule {
  public:
    NoiseSchedule(ScheduleKind kind, int n_steps);
    explicit NoiseSchedule(std::vector<double> betas);  // BadInput unless every beta is in (0, 1)

    int n_steps() const { return static_cast<int>(betas_.size()); }
    const std::vector<double>& betas() const { return betas_; }
    const std::vector<double>& alphas_cumprod() const { return alphas_cumprod_; }
    const std::vector<double>& alphas_cumprod_prev() const { return alphas_cumprod_prev_; }  // [0] = 1
    // q(X^{n-1} | X^n, X^0) = N(coef1 X^0 + coef2 X^n, posterior_variance).
    const std::vector<double>& posterior_variance() const { return posterior_variance_; }
    // log of the variance with [0] replaced by [1] (it is 0 at n = 0), as improved-diffusion clips it.
    const std::vector<double>& posterior_log_variance_clipped() const { return posterior_log_variance_; }
    const std::vector<double>& posterior_mean_coef1() const { return posterior_coef1_; }
    const std::vector<double>& posterior_mean_coef2() const { return posterior_coef2_; }

    // Eq. 6: sqrt(alpha_bar_n) x0 + sqrt(1 - alpha_bar_n) noise; x0 [B, ...], n [B] int64.
    torch::Tensor q_sample(const torch::Tensor& x0, const torch::Tensor& n, const torch::Tensor& noise) const;
    struct Posterior {
        torch::Tensor mean;          // [B, ...]
        torch::Tensor log_variance;  // [B, 1, ...] broadcastable
    };
    Posterior q_posterior(const torch::Tensor& x0, const torch::Tensor& x_n, const torch::Tensor& n) const;

    // values[n] for each n in `n` [B], shaped [B, 1, ..., 1] to broadcast against `like`.
    static torch::Tensor gather(const std::vector<double>& values, const torch::Tensor& n,
                                const torch::Tensor& like);

  private:
    std::vector<double> betas_, alphas_cumprod_, alphas_cumprod_prev_, posterior_variance_,
        posterior_log_variance_, posterior_coef1_, posterior_coef2_;
};

}  // namespace phasefusion::diffusion
