#pragma once

#include <cstddef>
#include <vector>

namespace phasefusion::phase {

// The reference (scalar, double precision) evaluation of the phase signal S of paper 3.2 for one
// clip. Optimised tensor versions are tested against this one.
//
// Frame convention: frames are 0..T-1 (the paper counts 1..t_T), and a clip's primary motion runs
// from frame t_s to frame t_e with 0 <= t_s < t_e <= T-1. Times are in frames (not seconds) and may
// be fractional. The signal of one clip is the concatenation [S^{0:t_s}, S^{t_s:t_e}, S^{t_e:T-1}]:
//   t in [0, t_s):      eq. 3 linear ramp, k = t / t_s           (k = 0 at frame 0, 1 at t_s)
//   t in [t_s, t_e]:    eq. 2 periodic,    k = (t - t_s) / (t_e - t_s)  (k = 0 at t_s, 1 at t_e)
//   t in (t_e, T-1]:    eq. 3 linear ramp, k = (T-1 - t) / (T-1 - t_e)  (k = 1 at t_e, 0 at T-1)
// A ramp is empty when t_s == 0 or t_e == T-1. Because every f_i is an integer, eq. 2 has period 1
// in k, so the periodic part takes the same value at t_s and t_e and S is continuous everywhere:
// the ramps start and end at a_i sin(2 pi p_i) + o_i (and the cos analogue), and S is 0 at frames 0
// and T-1 whenever the corresponding ramp is non-empty.
//
// Beyond T-1 (only supersampled evaluation reaches it, see evaluate_phase_signal) the last piece is
// continued analytically: the lead-out ramp with k < 0, or, when t_e == T-1, the periodic part with
// k > 1 (the next motion circle).

// The encoder's output for one clip: M phases, phase shifts in cycles (1 = one full turn).
struct PhaseParams {
    std::vector<double> amplitude;  // [M] a_i
    std::vector<double> phase;      // [M] p_i, cycles
    std::vector<double> offset;     // [M] o_i

    size_t n_phases() const { return amplitude.size(); }
};

// SinCos: 2 channels per phase, channel 2i the sin part of phase i and 2i+1 its cos part (eq. 2 and 3
// as written). SinOnly: 1 channel per phase, the sin part (DeepPhase's single-channel variant).
enum class SignalChannels { SinCos, SinOnly };

int signal_channel_count(size_t n_phases, SignalChannels channels);

// One phase's two parts at one time.
struct PhaseValue {
    double sin_part = 0;
    double cos_part = 0;
};

// Eq. 2: [a sin(2 pi (f k + p)) + o, a cos(2 pi (f k + p)) + o]. The argument is reduced to one
// cycle before multiplying by 2 pi, so k and k + 1 agree to rounding of f k + p. No validation.
PhaseValue periodic_phase_value(double amplitude, double phase, double offset, int frequency, double k);

// Eq. 3: k [a sin(2 pi p) + o, a cos(2 pi p) + o]. No validation.
PhaseValue linear_phase_value(double amplitude, double phase, double offset, double k);

enum class PhaseRegion { LeadIn, Periodic, LeadOut };

// Which piece of S frame time t falls in, and its time control k (see the table above).
struct PhaseTime {
    PhaseRegion region = PhaseRegion::Periodic;
    double k           = 0;
};

// BadInput unless n_frames >= 2, 0 <= ts < te <= n_frames - 1 (fields "n_frames", "ts", "te") and t
// is finite and >= 0 (field "t").
PhaseTime phase_time_k(double t, int n_frames, double ts, double te);

// S for one clip: [n_frames * supersample, C] row-major, C = signal_channel_count(M, channels).
// Sample s is at frame time t = s / supersample, so samples s = i * supersample reproduce the
// supersample = 1 signal exactly and the rest interpolate between frames (supplement 2); the last
// supersample - 1 samples lie beyond frame T-1 (see the header comment). freqs has M entries,
// each >= 1. BadInput, naming the field, for mismatched sizes, non-finite parameters, a bad window
// (as phase_time_k) or supersample < 1.
std::vector<double> evaluate_phase_signal(const PhaseParams& params, const std::vector<int>& freqs,
                                          int n_frames, double ts, double te, SignalChannels channels,
                                          int supersample = 1);

}  // namespace phasefusion::phase
