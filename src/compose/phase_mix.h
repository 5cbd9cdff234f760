#pragma once

#include <vector>

namespace phasefusion::compose {

// Paper fig. 3, blending two prompts: phase parameters X [3, M] (rows amplitude, phase in cycles,
// offset) of two prompts mixed with weight w in [0, 1] (0: all `a`). Each phase is blended as the
// phasor a e^{2 pi i p}, offsets linearly: since every frequency is shared, the mixed X's signal is
// exactly (1 - w) S_a + w S_b on any time grid (eq. 2 and eq. 3 are both linear in the phasor and
// the offset), and a phase never takes the long way round the circle as a linear blend of p would.
std::vector<float> mix_phase_params(const std::vector<float>& a, const std::vector<float>& b, double w);

// Partition of unity over a timeline's segments at time t: join i (1..n-1) at joins[i - 1] with a
// window of windows[i - 1] frames centred on it, a smoothstep from the segment before to the one
// after; a window of 0 is a cut at the join (the later segment from the join on). Returns n weights.
std::vector<double> segment_weights(double t, const std::vector<double>& joins,
                                    const std::vector<double>& windows);

}  // namespace phasefusion::compose
