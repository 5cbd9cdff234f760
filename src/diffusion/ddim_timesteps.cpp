#include "diffusion/ddim_timesteps.h"

#include <cmath>

#include "core/error.h"

namespace phasefusion::diffusion {

std::vector<int> ddim_timesteps(int N, int steps) {
    PF_EXPECT_INPUT(steps >= 1 && steps <= N, (Where{"", 0, "--steps"}),
                    "DDIM steps must be in [1, {}], got {}", N, steps);
    std::vector<int> out;
    // Evenly spaced over [0, N - 1] including both ends (for steps == N: every step).
    for (int i = steps - 1; i >= 0; --i)
        out.push_back(steps == 1
                          ? N - 1
                          : static_cast<int>(std::llround(static_cast<double>(i) * (N - 1) / (steps - 1))));
    return out;
}

}  // namespace phasefusion::diffusion
