#include "phase/phase_signal.h"

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace phasefusion::phase {

namespace {

// Keeps n_frames * supersample * channels far inside memory and int range.
constexpr long long kMaxSamples = 1LL << 26;

double turn_to_radians(double cycles) {
    // Reducing to [0, 1) first keeps sin/cos of large f k exact to the rounding of f k + p, which is
    // what makes k and k + 1 agree to ~1e-15 (eq. 2's period-1 property) instead of ~1e-13.
    return 2.0 * std::numbers::pi * (cycles - std::floor(cycles));
}

void validate_window(int n_frames, double ts, double te) {
    PF_EXPECT_INPUT(n_frames >= 2, (Where{"", 0, "n_frames"}),
                    "a phase signal needs at least 2 frames, got {}", n_frames);
    const double last = n_frames - 1;
    PF_EXPECT_INPUT(std::isfinite(ts) && ts >= 0 && ts < last, (Where{"", 0, "ts"}),
                    "{} is outside [0, {}) (frames 0..T-1, ts < te)", ts, last);
    PF_EXPECT_INPUT(std::isfinite(te) && te > ts && te <= last, (Where{"", 0, "te"}),
                    "{} is outside ({}, {}] (frames 0..T-1, ts < te)", te, ts, last);
}

PhaseTime time_k_unchecked(double t, double last, double ts, double te) {
    if (t < ts) return {PhaseRegion::LeadIn, t / ts};  // t >= 0, so ts > 0 here
    if (t <= te || te == last) return {PhaseRegion::Periodic, (t - ts) / (te - ts)};
    return {PhaseRegion::LeadOut, (last - t) / (last - te)};
}

}  // namespace

int signal_channel_count(size_t n_phases, SignalChannels channels) {
    return static_cast<int>(channels == SignalChannels::SinCos ? 2 * n_phases : n_phases);
}

PhaseValue periodic_phase_value(double amplitude, double phase, double offset, int frequency, double k) {
    const double angle = turn_to_radians(frequency * k + phase);
    return {amplitude * std::sin(angle) + offset, amplitude * std::cos(angle) + offset};
}

PhaseValue linear_phase_value(double amplitude, double phase, double offset, double k) {
    const double angle = turn_to_radians(phase);
    return {k * (amplitude * std::sin(angle) + offset), k * (amplitude * std::cos(angle) + offset)};
}

PhaseTime phase_time_k(double t, int n_frames, double ts, double te) {
    validate_window(n_frames, ts, te);
    PF_EXPECT_INPUT(std::isfinite(t) && t >= 0, (Where{"", 0, "t"}), "frame time {} must be >= 0", t);
    return time_k_unchecked(t, n_frames - 1, ts, te);
}

std::vector<double> evaluate_phase_signal(const PhaseParams& params, const std::vector<int>& freqs,
                                          int n_frames, double ts, double te, SignalChannels channels,
                                          int supersample) {
    const size_t m = params.n_phases();
    PF_EXPECT_INPUT(m >= 1, (Where{"", 0, "amplitude"}), "no phases");
    PF_EXPECT_INPUT(params.phase.size() == m && params.offset.size() == m, (Where{"", 0, "phase/offset"}),
                    "amplitude, phase and offset must have the same length, got {}, {}, {}", m,
                    params.phase.size(), params.offset.size());
    PF_EXPECT_INPUT(freqs.size() == m, (Where{"", 0, "freqs"}), "{} frequencies for {} phases", freqs.size(),
                    m);
    for (size_t i = 0; i < m; ++i) {
        PF_EXPECT_INPUT(freqs[i] >= 1, (Where{"", 0, fmt::format("freqs[{}]", i)}),
                        "frequencies are positive integers, got {}", freqs[i]);
        PF_EXPECT_INPUT(std::isfinite(params.amplitude[i]), (Where{"", 0, fmt::format("amplitude[{}]", i)}),
                        "not finite");
        PF_EXPECT_INPUT(std::isfinite(params.phase[i]), (Where{"", 0, fmt::format("phase[{}]", i)}),
                        "not finite");
        PF_EXPECT_INPUT(std::isfinite(params.offset[i]), (Where{"", 0, fmt::format("offset[{}]", i)}),
                        "not finite");
    }
    validate_window(n_frames, ts, te);
    PF_EXPECT_INPUT(supersample >= 1, (Where{"", 0, "supersample"}), "must be >= 1, got {}", supersample);

    const int n_channels      = signal_channel_count(m, channels);
    const long long n_samples = static_cast<long long>(n_frames) * supersample;
    PF_EXPECT_INPUT(n_samples * n_channels <= kMaxSamples, (Where{"", 0, "supersample"}),
                    "{} samples of {} channels is too large a signal", n_samples, n_channels);

    const bool sin_cos = channels == SignalChannels::SinCos;
    std::vector<double> signal(static_cast<size_t>(n_samples) * n_channels);  // [T * N, C]
    for (long long s = 0; s < n_samples; ++s) {
        // Division, not s * (1 / N): s = i * N must give exactly t = i.
        const double t     = static_cast<double>(s) / supersample;
        const PhaseTime at = time_k_unchecked(t, n_frames - 1, ts, te);
        double* row        = &signal[static_cast<size_t>(s) * n_channels];
        for (size_t i = 0; i < m; ++i) {
            const PhaseValue v =
                at.region == PhaseRegion::Periodic
                    ? periodic_phase_value(params.amplitude[i], params.phase[i], params.offset[i], freqs[i],
                                           at.k)  // eq. 2
                    : linear_phase_value(params.amplitude[i], params.phase[i], params.offset[i],
                                         at.k);  // eq. 3
            if (sin_cos) {
                row[2 * i]     = v.sin_part;
                row[2 * i + 1] = v.cos_part;
            } else {
                row[i] = v.sin_part;
            }
        }
    }
    return signal;
}

}  // namespace phasefusion::phase
