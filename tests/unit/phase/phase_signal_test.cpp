#include "phase/phase_signal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

#include "core/error.h"
#include "phase/frequency_set.h"

namespace phasefusion::phase {
namespace {

// M phases with seeded random parameters and the default frequency cycle 1 2 3 5 6 10 15 30 ...
struct Fixture {
    PhaseParams params;
    std::vector<int> freqs;
};

Fixture random_phases(int m, unsigned seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    Fixture f;
    for (int i = 0; i < m; ++i) {
        f.params.amplitude.push_back(u(rng));
        f.params.phase.push_back(u(rng));
        f.params.offset.push_back(u(rng));
    }
    const std::vector<int> divisors = positive_divisors(30);
    for (int i = 0; i < m; ++i) f.freqs.push_back(divisors[static_cast<size_t>(i) % divisors.size()]);
    return f;
}

double at(const std::vector<double>& s, int n_channels, long sample, int channel) {
    return s[static_cast<size_t>(sample) * n_channels + channel];
}

TEST(PhaseSignal, KnownValuesForOnePhase) {
    // a = 2, p = 1/4 cycle, o = 0.5, f = 1; T = 11, ts = 2, te = 6.
    const PhaseParams params{{2.0}, {0.25}, {0.5}};
    const std::vector<double> s = evaluate_phase_signal(params, {1}, 11, 2, 6, SignalChannels::SinCos);
    ASSERT_EQ(s.size(), 22u);
    const double expected[11][2] = {
        {0, 0},                    // frame 0: ramp k = 0
        {1.25, 0.25},              // ramp k = 1/2 of (a sin(pi/2) + o, a cos(pi/2) + o) = (2.5, 0.5)
        {2.5, 0.5},                // ts: k = 0, angle pi/2
        {0.5, -1.5},               // k = 1/4: angle pi
        {-1.5, 0.5},               // k = 1/2: angle 3 pi / 2
        {0.5, 2.5},                // k = 3/4: angle 2 pi
        {2.5, 0.5},                // te: k = 1, back to the start
        {2.5 * 0.75, 0.5 * 0.75},  // lead-out k = (10 - 7) / 4
        {1.25, 0.25},              // k = 1/2
        {2.5 * 0.25, 0.5 * 0.25},  // k = 1/4
        {0, 0}};                   // frame T-1: k = 0
    for (int t = 0; t < 11; ++t) {
        EXPECT_NEAR(at(s, 2, t, 0), expected[t][0], 1e-12) << "frame " << t << " sin part";
        EXPECT_NEAR(at(s, 2, t, 1), expected[t][1], 1e-12) << "frame " << t << " cos part";
    }
}

TEST(PhaseSignal, KnownValuesForAHigherFrequency) {
    // f = 2: two cycles between ts and te; a = 1, p = 0, o = -1.
    const PhaseParams params{{1.0}, {0.0}, {-1.0}};
    const std::vector<double> s = evaluate_phase_signal(params, {2}, 9, 0, 8, SignalChannels::SinCos);
    for (int t = 0; t <= 8; ++t) {
        const double angle = 2 * std::numbers::pi * 2 * t / 8.0;
        EXPECT_NEAR(at(s, 2, t, 0), std::sin(angle) - 1, 1e-12) << "frame " << t;
        EXPECT_NEAR(at(s, 2, t, 1), std::cos(angle) - 1, 1e-12) << "frame " << t;
    }
    EXPECT_NEAR(at(s, 2, 1, 0), 0.0, 1e-12);   // sin(pi/2) - 1
    EXPECT_NEAR(at(s, 2, 2, 1), -2.0, 1e-12);  // cos(pi) - 1
}

TEST(PhaseSignal, PeriodOneInK) {
    const Fixture f = random_phases(16);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uk(-2.0, 3.0);
    for (size_t i = 0; i < f.freqs.size(); ++i)
        for (int trial = 0; trial < 20; ++trial) {
            const double k     = uk(rng);
            const PhaseValue a = periodic_phase_value(f.params.amplitude[i], f.params.phase[i],
                                                      f.params.offset[i], f.freqs[i], k);
            const PhaseValue b = periodic_phase_value(f.params.amplitude[i], f.params.phase[i],
                                                      f.params.offset[i], f.freqs[i], k + 1);
            EXPECT_NEAR(a.sin_part, b.sin_part, 1e-12) << "phase " << i << " f " << f.freqs[i] << " k " << k;
            EXPECT_NEAR(a.cos_part, b.cos_part, 1e-12) << "phase " << i << " f " << f.freqs[i] << " k " << k;
        }
    // A non-integer frequency would break it: the property is not vacuous.
    const PhaseValue a = periodic_phase_value(1, 0, 0, 1, 0.25);
    const PhaseValue b = periodic_phase_value(1, 0, 0, 1, 0.75);
    EXPECT_GT(std::abs(a.sin_part - b.sin_part), 1.0);
}

TEST(PhaseSignal, SupersampledSignalPastTheEndContinuesTheCircle) {
    // te = T-1: samples beyond T-1 are the periodic part at k > 1, i.e. the next circle's start.
    const Fixture f  = random_phases(8);
    const int n      = 4;
    const int ts     = 5;
    const int t_last = 24;
    const std::vector<double> s =
        evaluate_phase_signal(f.params, f.freqs, t_last + 1, ts, t_last, SignalChannels::SinCos, n);
    for (int j = 1; j < n; ++j)
        for (int c = 0; c < 16; ++c)
            EXPECT_NEAR(at(s, 16, t_last * n + j, c), at(s, 16, ts * n + j, c), 1e-12)
                << "j " << j << " c " << c;
}

TEST(PhaseSignal, ContinuousAtTsAndTe) {
    const Fixture f    = random_phases(8);
    const int n_frames = 40, ts = 7, te = 29;
    // Left and right limits at the joins: each piece's own formula evaluated at the join.
    for (size_t i = 0; i < f.freqs.size(); ++i) {
        const double a = f.params.amplitude[i], p = f.params.phase[i], o = f.params.offset[i];
        const PhaseValue ramp_end     = linear_phase_value(a, p, o, 1.0);                // lead-in, t -> ts-
        const PhaseValue circle_start = periodic_phase_value(a, p, o, f.freqs[i], 0.0);  // t -> ts+
        const PhaseValue circle_end   = periodic_phase_value(a, p, o, f.freqs[i], 1.0);  // t -> te-
        EXPECT_NEAR(ramp_end.sin_part, circle_start.sin_part, 1e-12) << "ts, phase " << i;
        EXPECT_NEAR(ramp_end.cos_part, circle_start.cos_part, 1e-12) << "ts, phase " << i;
        EXPECT_NEAR(circle_end.sin_part, ramp_end.sin_part, 1e-12) << "te, phase " << i;  // lead-out at k = 1
        EXPECT_NEAR(circle_end.cos_part, ramp_end.cos_part, 1e-12) << "te, phase " << i;
    }
    // phase_time_k sends t -> ts- and t -> te+ to the ramps with k -> 1.
    const PhaseTime before = phase_time_k(ts - 1e-9, n_frames, ts, te);
    const PhaseTime after  = phase_time_k(te + 1e-9, n_frames, ts, te);
    EXPECT_EQ(before.region, PhaseRegion::LeadIn);
    EXPECT_EQ(after.region, PhaseRegion::LeadOut);
    EXPECT_NEAR(before.k, 1.0, 1e-9);
    EXPECT_NEAR(after.k, 1.0, 1e-9);
    EXPECT_EQ(phase_time_k(ts, n_frames, ts, te).region, PhaseRegion::Periodic);
    EXPECT_EQ(phase_time_k(te, n_frames, ts, te).k, 1.0);

    // A finely supersampled evaluation: the samples on the joins are those limits, and the samples
    // next to them differ by no more than the slope of their piece allows (mean value theorem), so
    // a jump at a join would show.
    const int n       = 1000;
    const double h    = 1.0 / n;
    const int c_count = 16;
    const std::vector<double> s =
        evaluate_phase_signal(f.params, f.freqs, n_frames, ts, te, SignalChannels::SinCos, n);
    for (int c = 0; c < c_count; ++c) {
        const size_t i = static_cast<size_t>(c / 2);
        const double a = f.params.amplitude[i], p = f.params.phase[i], o = f.params.offset[i];
        const PhaseValue r          = linear_phase_value(a, p, o, 1.0);
        const double limit          = c % 2 == 0 ? r.sin_part : r.cos_part;
        const double circle_slope   = std::abs(a) * 2 * std::numbers::pi * f.freqs[i] / (te - ts);
        const double lead_in_slope  = std::abs(limit) / ts,
                     lead_out_slope = std::abs(limit) / (n_frames - 1 - te);
        const long at_ts = static_cast<long>(ts) * n, at_te = static_cast<long>(te) * n;
        EXPECT_NEAR(at(s, c_count, at_ts, c), limit, 1e-12) << "channel " << c;
        EXPECT_NEAR(at(s, c_count, at_te, c), limit, 1e-12) << "channel " << c;
        auto step = [&](long a_sample, long b_sample) {
            return std::abs(at(s, c_count, a_sample, c) - at(s, c_count, b_sample, c));
        };
        EXPECT_LE(step(at_ts - 1, at_ts), h * lead_in_slope * (1 + 1e-6) + 1e-13) << "channel " << c;
        EXPECT_LE(step(at_ts, at_ts + 1), h * circle_slope * (1 + 1e-6) + 1e-13) << "channel " << c;
        EXPECT_LE(step(at_te - 1, at_te), h * circle_slope * (1 + 1e-6) + 1e-13) << "channel " << c;
        EXPECT_LE(step(at_te, at_te + 1), h * lead_out_slope * (1 + 1e-6) + 1e-13) << "channel " << c;
    }
}

TEST(PhaseSignal, ZeroAtTheClipEnds) {
    const Fixture f    = random_phases(12);
    const int n_frames = 30;
    const std::vector<double> s =
        evaluate_phase_signal(f.params, f.freqs, n_frames, 4, 20, SignalChannels::SinCos);
    bool any_nonzero = false;
    for (int c = 0; c < 24; ++c) {
        EXPECT_EQ(at(s, 24, 0, c), 0.0) << "frame 0, channel " << c;
        EXPECT_EQ(at(s, 24, n_frames - 1, c), 0.0) << "frame T-1, channel " << c;
        any_nonzero = any_nonzero || at(s, 24, 4, c) != 0.0;
    }
    EXPECT_TRUE(any_nonzero);
}

TEST(PhaseSignal, EmptyRampsStartAndEndOnTheCircle) {
    const Fixture f             = random_phases(3);
    const std::vector<double> s = evaluate_phase_signal(f.params, f.freqs, 10, 0, 9, SignalChannels::SinCos);
    for (size_t i = 0; i < 3; ++i) {
        const PhaseValue v = periodic_phase_value(f.params.amplitude[i], f.params.phase[i],
                                                  f.params.offset[i], f.freqs[i], 0.0);
        EXPECT_DOUBLE_EQ(at(s, 6, 0, 2 * static_cast<int>(i)), v.sin_part);
        EXPECT_NEAR(at(s, 6, 9, 2 * static_cast<int>(i)), v.sin_part, 1e-12);
        EXPECT_NE(v.sin_part, 0.0);
    }
}

TEST(PhaseSignal, SupersamplingKeepsTheFrameSamples) {
    const Fixture f = random_phases(10);
    const std::vector<double> once =
        evaluate_phase_signal(f.params, f.freqs, 33, 3.5, 27, SignalChannels::SinCos);
    for (int n : {2, 3, 7}) {
        const std::vector<double> fine =
            evaluate_phase_signal(f.params, f.freqs, 33, 3.5, 27, SignalChannels::SinCos, n);
        ASSERT_EQ(fine.size(), once.size() * n);
        for (int t = 0; t < 33; ++t)
            for (int c = 0; c < 20; ++c)
                ASSERT_EQ(at(fine, 20, static_cast<long>(t) * n, c), at(once, 20, t, c))
                    << "x" << n << ", frame " << t << ", channel " << c;
        EXPECT_NE(at(fine, 20, 1, 0), at(once, 20, 0, 0));  // the in-between samples are new
    }
}

TEST(PhaseSignal, SinOnlyIsTheEvenChannels) {
    const Fixture f = random_phases(9);
    const std::vector<double> both =
        evaluate_phase_signal(f.params, f.freqs, 25, 2, 21, SignalChannels::SinCos, 2);
    const std::vector<double> sin_only =
        evaluate_phase_signal(f.params, f.freqs, 25, 2, 21, SignalChannels::SinOnly, 2);
    ASSERT_EQ(signal_channel_count(9, SignalChannels::SinOnly), 9);
    ASSERT_EQ(signal_channel_count(9, SignalChannels::SinCos), 18);
    ASSERT_EQ(sin_only.size() * 2, both.size());
    for (long sample = 0; sample < 50; ++sample)
        for (int i = 0; i < 9; ++i)
            ASSERT_EQ(at(sin_only, 9, sample, i), at(both, 18, sample, 2 * i)) << "sample " << sample;
}

bool throws_bad_input(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind() == ErrorKind::BadInput;
    }
    return false;
}

TEST(PhaseSignal, BadInputs) {
    const Fixture f = random_phases(4);
    auto eval       = [&](PhaseParams p, std::vector<int> freqs, int n_frames, double ts, double te, int n) {
        return [=] { evaluate_phase_signal(p, freqs, n_frames, ts, te, SignalChannels::SinCos, n); };
    };
    const double nan        = std::numeric_limits<double>::quiet_NaN();
    PhaseParams short_phase = f.params;
    short_phase.phase.pop_back();
    PhaseParams nan_amplitude  = f.params;
    nan_amplitude.amplitude[2] = nan;
    EXPECT_NO_THROW(eval(f.params, f.freqs, 20, 2, 15, 1)());
    EXPECT_TRUE(throws_bad_input(eval(short_phase, f.freqs, 20, 2, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(nan_amplitude, f.freqs, 20, 2, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, {1, 2, 3}, 20, 2, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, {1, 0, 3, 5}, 20, 2, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 20, 15, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 20, -1, 15, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 20, 2, 19.5, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 20, 2, nan, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 1, 0, 0, 1)));
    EXPECT_TRUE(throws_bad_input(eval(f.params, f.freqs, 20, 2, 15, 0)));
    EXPECT_TRUE(throws_bad_input(eval(PhaseParams{}, {}, 20, 2, 15, 1)));
    EXPECT_TRUE(throws_bad_input([] { phase_time_k(-0.5, 20, 2, 15); }));
    try {
        evaluate_phase_signal(f.params, f.freqs, 20, 2, 25, SignalChannels::SinCos);
        ADD_FAILURE() << "te beyond the clip was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.where().field, "te");
    }
}

}  // namespace
}  // namespace phasefusion::phase
