#pragma once

#include <cstdint>
#include <vector>

namespace phasefusion::compose {

// How one prompt's motion unfolds in time, in frames: the primary motion's period (te - ts) and
// the lead-in and lead-out around it (the eq. 3 ramps), as the timing head predicts them.
struct SegmentTiming {
    double period   = 40;
    double lead_in  = 0;
    double lead_out = 0;
};

// The time control of n frames (paper 3.4, phase repetition): a ramp k = t / ts over the lead-in
// (eq. 3), whole cycles k = (t - ts) / period over the middle (eq. 2, periodic), and a ramp down to
// 0 over the lead-out. The lead-out starts where a cycle ends (k an integer), as in training, where
// it joins the periodic part at k = 1; so the middle is a whole number of periods and what is left
// over lengthens the ramps. Lengths shorter than lead-in + period + lead-out shrink the ramps first
// (the cadence is what the eye notices), then drop them: a clip shorter than one period is the
// start of one cycle. Without a lead-out the cycles run to the last frame.
struct TimeGrid {
    std::vector<float> k;           // [n]
    std::vector<uint8_t> periodic;  // [n] 1 inside [ts, te]
    int ts = 0, te = 0;             // first and last periodic frame
    int n_cycles  = 0;              // whole cycles between ts and te (0: the periodic part is open)
    double period = 0;              // frames per cycle actually used
    int n_frames  = 0;
};

// The time control at any frame time t, fractional or outside [0, n_frames - 1] (composition
// evaluates between frames for other fps and tempos, and past a segment's end to blend its join):
// inside, exactly what plan_time_grid stores at integer t; outside, the first or last piece
// continued analytically (a ramp with k < 0, or the next motion circle where the cycles are open).
struct GridPoint {
    float k       = 0;
    bool periodic = false;
};
GridPoint time_grid_at(const TimeGrid& grid, double t);

// A loop (paper 3.4, phase repetition with no ramps): every frame on the motion circle, k = t /
// period, open at both ends so that frame n_cycles * period is frame 0 of the next cycle.
TimeGrid loop_time_grid(int n_frames, double period);

// BadInput for n_frames < 1 or a period that is not finite and >= 1.
TimeGrid plan_time_grid(int n_frames, const SegmentTiming& timing);

}  // namespace phasefusion::compose
