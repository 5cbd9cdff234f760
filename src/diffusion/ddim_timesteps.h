#pragma once

#include <vector>

namespace phasefusion::diffusion {

// The DDIM step indices, descending: `steps` of 0..N-1, evenly spaced, always ending at 0.
// Torch-free: the libtorch sampler (samplers.h) and the runtime's (infer/phase_sampler.h) share it.
std::vector<int> ddim_timesteps(int n_schedule_steps, int steps);

}  // namespace phasefusion::diffusion
