// One DDPM and one DDIM step against improved-diffusion's formulas (Nichol & Dhariwal 2021,
// gaussian_diffusion.py: q_posterior_mean_variance, p_sample, ddim_sample) written out here in
// double precision from the schedule's definition, not through NoiseSchedule's own tables.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "diffusion/noise_schedule.h"
#include "diffusion/samplers.h"

namespace phasefusion::diffusion {
namespace {

// improved-diffusion's "linear" schedule for N steps: betas linspace(scale 1e-4, scale 0.02), scale = 1000 /
// N.
std::vector<double> linear_betas(int N) {
    const double scale = 1000.0 / N, lo = scale * 1e-4, hi = scale * 0.02;
    std::vector<double> b(N);
    for (int i = 0; i < N; ++i) b[i] = lo + (hi - lo) * i / (N - 1);
    return b;
}

std::vector<double> cumprod_alphas(const std::vector<double>& betas) {
    std::vector<double> a(betas.size());
    double p = 1;
    for (size_t i = 0; i < betas.size(); ++i) a[i] = p *= 1 - betas[i];
    return a;
}

std::vector<double> values(const torch::Tensor& t) {
    auto d = t.to(torch::kDouble).contiguous();
    return std::vector<double>(d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
}

// Float32 inputs and outputs: the API computes in float after double coefficients, 1e-5 abs on
// O(1) values is a few float ulps with room.
constexpr double kTol = 2e-5;

TEST(SamplerStep, LinearScheduleIsImprovedDiffusions) {
    const NoiseSchedule s(ScheduleKind::Linear, 100);
    const auto b = linear_betas(100);
    const auto a = cumprod_alphas(b);
    for (int i = 0; i < 100; ++i) {
        EXPECT_NEAR(s.betas()[i], b[i], 1e-15) << i;
        EXPECT_NEAR(s.alphas_cumprod()[i], a[i], 1e-13) << i;
    }
}

TEST(SamplerStep, DdpmStepIsThePosteriorMeanPlusItsClippedStd) {
    const int N = 100;
    const NoiseSchedule s(ScheduleKind::Linear, N);
    const auto beta = linear_betas(N);
    const auto ab   = cumprod_alphas(beta);
    torch::manual_seed(11);
    const auto x_n = torch::randn({2, 3, 4}), x0 = torch::randn({2, 3, 4}), z = torch::randn({2, 3, 4});
    const auto vx = values(x_n), v0 = values(x0), vz = values(z);
    auto post_var = [&](int n) {
        const double prev = n > 0 ? ab[n - 1] : 1.0;
        return beta[n] * (1 - prev) / (1 - ab[n]);
    };
    for (int n : {0, 1, 37, 99}) {
        const double prev = n > 0 ? ab[n - 1] : 1.0;
        const double c1   = beta[n] * std::sqrt(prev) / (1 - ab[n]);
        const double c2   = (1 - prev) * std::sqrt(1 - beta[n]) / (1 - ab[n]);
        const double logv = std::log(n == 0 ? post_var(1) : post_var(n));  // clipped at n = 0
        const auto got    = values(ddpm_step(s, x_n, x0, n, z));
        for (size_t i = 0; i < got.size(); ++i) {
            const double mean = c1 * v0[i] + c2 * vx[i];
            const double want = mean + (n > 0 ? std::exp(0.5 * logv) * vz[i] : 0.0);
            ASSERT_NEAR(got[i], want, kTol) << "n " << n << " element " << i;
        }
    }
}

TEST(SamplerStep, DdimStepIsSongEtAlsUpdate) {
    const int N = 100;
    const NoiseSchedule s(ScheduleKind::Linear, N);
    const auto ab = cumprod_alphas(linear_betas(N));
    torch::manual_seed(12);
    const auto x_n = torch::randn({2, 3, 4}), x0 = torch::randn({2, 3, 4}), z = torch::randn({2, 3, 4});
    const auto vx = values(x_n), v0 = values(x0), vz = values(z);
    struct Case {
        int n, n_prev;
        double eta;
    } cases[] = {{99, 79, 0.0}, {37, 17, 0.0}, {37, 17, 1.0}, {57, 36, 0.5}, {17, -1, 0.0}, {0, -1, 1.0}};
    for (const auto& c : cases) {
        const double a = ab[c.n], ap = c.n_prev >= 0 ? ab[c.n_prev] : 1.0;
        const double sigma = c.eta * std::sqrt((1 - ap) / (1 - a)) * std::sqrt(1 - a / ap);
        const auto got     = values(ddim_step(s, x_n, x0, c.n, c.n_prev, c.eta, z));
        for (size_t i = 0; i < got.size(); ++i) {
            const double eps  = (std::sqrt(1 / a) * vx[i] - v0[i]) / std::sqrt(1 / a - 1);
            const double mean = v0[i] * std::sqrt(ap) + std::sqrt(1 - ap - sigma * sigma) * eps;
            const double want = mean + (c.n != 0 ? sigma * vz[i] : 0.0);
            ASSERT_NEAR(got[i], want, kTol)
                << "n " << c.n << " -> " << c.n_prev << " eta " << c.eta << " element " << i;
        }
    }
}

}  // namespace
}  // namespace phasefusion::diffusion
