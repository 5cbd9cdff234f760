#include "diffusion/phase_latent.h"

#include <torch/torch.h>

#include <cmath>

#include "core/error.h"

namespace phasefusion::diffusion {

torch::Tensor to_cartesian(const torch::Tensor& X) {
    PF_CHECK(X.dim() == 3 && X.size(1) == 3, "X must be [B, 3, M]");
    auto a = X.select(1, 0), angle = 2 * M_PI * X.select(1, 1), o = X.select(1, 2);
    return torch::stack({a * torch::cos(angle), a * torch::sin(angle), o}, 1);
}

torch::Tensor from_cartesian(const torch::Tensor& Z) {
    PF_CHECK(Z.dim() == 3 && Z.size(1) == 3, "Z must be [B, 3, M]");
    auto u = Z.select(1, 0), v = Z.select(1, 1);
    auto a = torch::sqrt(u * u + v * v + 1e-12);
    auto p = torch::atan2(v, u) / (2 * M_PI);
    return torch::stack({a, p, Z.select(1, 2)}, 1);
}

LatentStats LatentStats::from_samples(const torch::Tensor& Z, double min_std) {
    PF_CHECK(Z.dim() == 3 && Z.size(0) >= 1, "Z must be [N, 3, M]");
    auto z = Z.to(torch::kDouble);
    return {z.mean(0).to(torch::kFloat),
            (Z.size(0) > 1 ? z.std(0, /*unbiased=*/false) : torch::ones_like(z[0]))
                .clamp_min(min_std)
                .to(torch::kFloat)};
}

}  // namespace phasefusion::diffusion
