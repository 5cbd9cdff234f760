#include "infer/phase_sampler.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "diffusion/ddim_timesteps.h"
#include "infer/normal_rng.h"

namespace phasefusion::infer {
namespace {

double cosine_alpha_bar(double u) {
    const double s = 0.008, c = std::cos((u + s) / (1 + s) * M_PI / 2);
    return c * c;
}

}  // namespace

ScheduleTable ScheduleTable::make(diffusion::ScheduleKind kind, int n) {
    PF_EXPECT_INPUT(n >= 2, (Where{"", 0, "config.diffusion_steps"}), "need at least 2 steps, got {}", n);
    ScheduleTable t;
    t.betas.resize(n);
    if (kind == diffusion::ScheduleKind::Linear) {
        const double scale = 1000.0 / n, lo = scale * 1e-4, hi = scale * 0.02;
        for (int i = 0; i < n; ++i) t.betas[i] = lo + (hi - lo) * i / (n - 1);
    } else {
        for (int i = 0; i < n; ++i)
            t.betas[i] = std::min(1.0 - cosine_alpha_bar(static_cast<double>(i + 1) / n) /
                                            cosine_alpha_bar(static_cast<double>(i) / n),
                                  0.999);
    }
    t.alphas_cumprod.resize(n);
    std::vector<double> prev(n), var(n);
    double prod = 1;
    for (int i = 0; i < n; ++i) {
        prev[i] = prod;
        prod *= 1 - t.betas[i];
        t.alphas_cumprod[i] = prod;
    }
    t.posterior_mean_coef1.resize(n);
    t.posterior_mean_coef2.resize(n);
    t.posterior_log_variance_clipped.resize(n);
    for (int i = 0; i < n; ++i) {
        const double ab = t.alphas_cumprod[i], ab_prev = prev[i], beta = t.betas[i];
        var[i]                    = beta * (1 - ab_prev) / (1 - ab);
        t.posterior_mean_coef1[i] = beta * std::sqrt(ab_prev) / (1 - ab);
        t.posterior_mean_coef2[i] = (1 - ab_prev) * std::sqrt(1 - beta) / (1 - ab);
    }
    for (int i = 0; i < n; ++i) t.posterior_log_variance_clipped[i] = std::log(i == 0 ? var[1] : var[i]);
    return t;
}

std::vector<float> guided_x0(const Denoiser& d, const std::vector<float>& x_n, int n,
                             const std::vector<float>& tokens, int passes, const SamplingOptions& o) {
    const size_t K = x_n.size();
    std::vector<float> xs(K * passes), all(K * passes);
    for (int p = 0; p < passes; ++p) std::copy(x_n.begin(), x_n.end(), xs.begin() + p * K);
    d.forward(xs.data(), passes, n, tokens.data(), all.data());
    std::vector<float> x0(K);
    const float s = static_cast<float>(o.guidance), ps = static_cast<float>(o.pose_scale);
    if (passes == 1) {
        std::copy(all.begin(), all.begin() + K, x0.begin());
    } else if (passes == 2) {
        // Rows [cond, uncond]: x0_u + scale (x0_c - x0_u), as diffusion::guided_x0.
        for (size_t i = 0; i < K; ++i) x0[i] = all[K + i] + s * (all[i] - all[K + i]);
    } else {
        // Rows [(j, c), (null, c), (null, null)].
        for (size_t i = 0; i < K; ++i) {
            const float jc = all[i], c = all[K + i], u = all[2 * K + i];
            x0[i] = u + s * (c - u) + ps * (jc - c);
        }
    }
    return x0;
}

std::vector<float> sample_latent(const ScheduleTable& sch, const Denoiser& d, const float* text,
                                 const float* pose, const SamplingOptions& o) {
    const size_t K = static_cast<size_t>(3) * d.n_phases();
    // The passes of diffusion::guided_x0 (Batched): the rows it concatenates, in its order.
    std::vector<float> tokens = d.condition_tokens(text, pose);
    int passes                = 1;
    if (o.guidance != 1.0) {
        if (pose && o.pose_scale >= 0) {
            auto text_only = d.condition_tokens(text, nullptr), uncond = d.condition_tokens(nullptr, nullptr);
            tokens.insert(tokens.end(), text_only.begin(), text_only.end());
            tokens.insert(tokens.end(), uncond.begin(), uncond.end());
            passes = 3;
        } else {
            auto uncond = d.condition_tokens(nullptr, nullptr);
            tokens.insert(tokens.end(), uncond.begin(), uncond.end());
            passes = 2;
        }
    }
    NormalRng rng(o.seed);
    std::vector<float> x(K), noise(K);
    rng.fill(x.data(), K);  // X^N
    if (o.ddpm) {
        for (int n = sch.n_steps() - 1; n >= 0; --n) {
            auto x0 = guided_x0(d, x, n, tokens, passes, o);
            rng.fill(noise.data(), K);
            const float c1 = static_cast<float>(sch.posterior_mean_coef1[n]),
                        c2 = static_cast<float>(sch.posterior_mean_coef2[n]),
                        sd = static_cast<float>(std::exp(0.5 * sch.posterior_log_variance_clipped[n]));
            for (size_t i = 0; i < K; ++i) {
                const float mean = c1 * x0[i] + c2 * x[i];
                x[i]             = n == 0 ? mean : mean + sd * noise[i];
            }
            if (o.on_step) o.on_step();
        }
        return x;
    }
    const auto steps = diffusion::ddim_timesteps(sch.n_steps(), o.steps);
    for (size_t si = 0; si < steps.size(); ++si) {
        const int n = steps[si], n_prev = si + 1 < steps.size() ? steps[si + 1] : -1;
        auto x0 = guided_x0(d, x, n, tokens, passes, o);
        rng.fill(noise.data(), K);  // drawn every step, used or not, as the torch sampler does
        const double ab = sch.alphas_cumprod[n], ab_prev = n_prev >= 0 ? sch.alphas_cumprod[n_prev] : 1.0;
        const double sigma = o.eta * std::sqrt((1 - ab_prev) / (1 - ab)) * std::sqrt(1 - ab / ab_prev);
        const float a = static_cast<float>(std::sqrt(1 / ab)), b = static_cast<float>(std::sqrt(1 / ab - 1)),
                    c        = static_cast<float>(std::sqrt(ab_prev)),
                    e        = static_cast<float>(std::sqrt(std::max(0.0, 1 - ab_prev - sigma * sigma))),
                    sg       = static_cast<float>(sigma);
        const bool add_noise = !(n_prev < 0 || sigma == 0);
        for (size_t i = 0; i < K; ++i) {
            const float eps  = (a * x[i] - x0[i]) / b;
            const float mean = c * x0[i] + e * eps;
            x[i]             = add_noise ? mean + sg * noise[i] : mean;
        }
        if (o.on_step) o.on_step();
    }
    return x;
}

}  // namespace phasefusion::infer
