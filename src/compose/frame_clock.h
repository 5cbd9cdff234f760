#pragma once

#include <vector>

namespace phasefusion::compose {

// Output frames at any fps and tempo over the model's own time (supplement 2): the model was
// trained at model_fps, and its decoder is a convolution over model frames, so motion at another
// rate is read off the phase signal at fractional model times, never by resampling joints.
struct FrameClock {
    double fps       = 20;  // output frames per second, [1, 240]
    double tempo     = 1;   // > 1 plays faster: more model time per second, [0.5, 2]
    double model_fps = 20;

    // Model frames per output frame.
    double step() const { return tempo * model_fps / fps; }
};

// BadInput (fields "--fps", "--tempo") outside the ranges above.
void validate_clock(const FrameClock& clock);

// Where the decoder is evaluated: `density` interleaved sub-grids of model frames, sub-grid g at
// model times g / density + m for m in [m_first, m_first + n_m), each decoded as one sequence at the
// decoder's own spacing of one model frame. Output frame j (model time t0 + j * step) reads lattice
// point q0 = (g0, m0) and its successor q1 with weight w1; w1 is 0 where the time lies on the lattice,
// which is every frame when a density up to max_density makes step * density whole (60 fps: 3,
// 24 fps: 6), else the nearest two points are interpolated (at most 1 / (2 max_density) frame apart).
struct LatticePlan {
    int density = 1;
    int m_first = 0;
    int n_m     = 0;
    struct Read {
        int g0 = 0, m0 = 0, g1 = 0, m1 = 0;  // m relative to m_first
        float w1 = 0;
    };
    std::vector<Read> reads;  // [n_out]

    double time_of(int g, int m) const { return static_cast<double>(g) / density + m_first + m; }
};

// n_out output frames from model time t0 (a whole number), `context` extra model frames decoded on
// each side (a loop's seam needs the decoder to see the next cycle; 0 keeps the clip edges as trained).
LatticePlan plan_lattice(int n_out, double step, int t0 = 0, int context = 0, int max_density = 24);

}  // namespace phasefusion::compose
