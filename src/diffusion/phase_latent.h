#pragma once

#include <torch/types.h>

namespace phasefusion::diffusion {

// The space the diffusion model works in. The PAE's X [B, 3, M] holds per phase amplitude a >= 0,
// phase p in cycles and offset o. A phase is an angle: diffusing p directly puts a seam at
// p = +-0.5 where two nearly equal motions lie a whole cycle apart, and a Gaussian on p knows
// nothing of that. We diffuse the Cartesian form instead, Z = (a cos 2 pi p, a sin 2 pi p, o): it is
// a bijection for a > 0, the phase signal (eq. 2, 3) is linear in it
// (a sin(2 pi (f k + p)) = sin(2 pi f k) Z1 + cos(2 pi f k) Z0 ... ), so nearby Z decode to nearby
// motion, and it keeps the paper's 3 x M shape. When a -> 0 the phase is meaningless and so is
// its error: the Cartesian form weighs it out automatically.

// X [B, 3, M] (a, p, o) -> Z [B, 3, M] (a cos 2 pi p, a sin 2 pi p, o).
torch::Tensor to_cartesian(const torch::Tensor& X);
// Z -> X, differentiable (a tiny epsilon keeps sqrt finite at the origin); p in (-0.5, 0.5].
torch::Tensor from_cartesian(const torch::Tensor& Z);

// Per-entry mean and std of Z over the training samples (stored in the model): the network sees
// (Z - mean) / std, so every entry is O(1) whatever its phase's amplitude.
struct LatentStats {
    torch::Tensor mean, std;  // [3, M]

    static LatentStats from_samples(const torch::Tensor& Z, double min_std = 1e-3);  // Z [N, 3, M]
    torch::Tensor normalize(const torch::Tensor& Z) const { return (Z - mean) / std; }
    torch::Tensor denormalize(const torch::Tensor& Zn) const { return Zn * std + mean; }
};

}  // namespace phasefusion::diffusion
