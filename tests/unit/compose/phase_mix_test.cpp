// Blending two prompts (paper fig. 3) and the partition of unity that cross-fades a timeline's joins.
#include "compose/phase_mix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "phase/phase_signal.h"

namespace phasefusion::compose {
namespace {

std::vector<float> random_x(std::mt19937& rng, int M) {
    std::uniform_real_distribution<float> amp(0.1f, 2.f), ph(-0.5f, 0.5f), off(-1.f, 1.f);
    std::vector<float> x(3 * M);
    for (int i = 0; i < M; ++i) x[i] = amp(rng), x[M + i] = ph(rng), x[2 * M + i] = off(rng);
    return x;
}

phase::PhaseValue value(const std::vector<float>& x, int M, int i, int f, double k, bool periodic) {
    return periodic ? phase::periodic_phase_value(x[i], x[M + i], x[2 * M + i], f, k)
                    : phase::linear_phase_value(x[i], x[M + i], x[2 * M + i], k);
}

// The mixed parameters' signal is the blend of the two signals, on the cycle and on the ramps.
TEST(PhaseMix, SignalOfTheMixIsTheMixOfTheSignals) {
    std::mt19937 rng(1);
    const int M        = 8;
    const int freqs[M] = {1, 2, 3, 4, 6, 8, 12, 24};
    for (int trial = 0; trial < 20; ++trial) {
        const auto a = random_x(rng, M), b = random_x(rng, M);
        const double w = std::uniform_real_distribution<double>(0, 1)(rng);
        const auto m   = mix_phase_params(a, b, w);
        for (int i = 0; i < M; ++i)
            for (double k : {0.0, 0.13, 0.5, 0.77, 1.0, 2.4})
                for (bool periodic : {true, false}) {
                    const auto va = value(a, M, i, freqs[i], k, periodic),
                               vb = value(b, M, i, freqs[i], k, periodic);
                    const auto vm = value(m, M, i, freqs[i], k, periodic);
                    // float parameters: a few 1e-7 of O(1) values
                    EXPECT_NEAR(vm.sin_part, (1 - w) * va.sin_part + w * vb.sin_part, 2e-6);
                    EXPECT_NEAR(vm.cos_part, (1 - w) * va.cos_part + w * vb.cos_part, 2e-6);
                }
    }
}

TEST(PhaseMix, EndsAreTheTwoPromptsAndPhasesTakeTheShortWay) {
    std::mt19937 rng(2);
    const int M  = 4;
    const auto a = random_x(rng, M), b = random_x(rng, M);
    const auto m0 = mix_phase_params(a, b, 0), m1 = mix_phase_params(a, b, 1);
    for (int i = 0; i < M; ++i) {
        EXPECT_NEAR(m0[i], a[i], 1e-6);
        EXPECT_NEAR(m1[i], b[i], 1e-6);
        // Phases in cycles, compared modulo one turn.
        EXPECT_NEAR(std::remainder(m0[M + i] - a[M + i], 1.0), 0, 1e-6);
        EXPECT_NEAR(std::remainder(m1[M + i] - b[M + i], 1.0), 0, 1e-6);
    }
    // Equal amplitudes at phases 0.45 and -0.45: the halfway phase is 0.5 (across the seam), not 0.
    std::vector<float> p = {1, 0.45f, 0}, q = {1, -0.45f, 0};
    const auto h = mix_phase_params(p, q, 0.5);
    EXPECT_NEAR(std::abs(h[1]), 0.5, 1e-6);
    EXPECT_NEAR(h[0], std::cos(2 * M_PI * 0.05), 1e-6);
    EXPECT_THROW(mix_phase_params(p, q, 1.5), Error);
    EXPECT_THROW(mix_phase_params(p, q, -0.1), Error);
}

TEST(SegmentWeights, PartitionOfUnityWithASmoothstepAtEachJoin) {
    const std::vector<double> joins = {100, 200}, windows = {20, 0};
    for (double t = -10; t < 300; t += 0.5) {
        const auto w = segment_weights(t, joins, windows);
        ASSERT_EQ(w.size(), 3u);
        EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12) << t;
        for (double x : w) EXPECT_GE(x, 0.0);
    }
    EXPECT_EQ(segment_weights(89.9, joins, windows)[0], 1.0);          // before the window
    EXPECT_EQ(segment_weights(110.1, joins, windows)[1], 1.0);         // after it
    EXPECT_NEAR(segment_weights(100, joins, windows)[1], 0.5, 1e-12);  // centred on the join
    EXPECT_NEAR(segment_weights(95, joins, windows)[1], 0.25 * 0.25 * (3 - 0.5), 1e-12);
    // A window of 0 is a cut: the later segment from the join on.
    EXPECT_EQ(segment_weights(199.999, joins, windows)[1], 1.0);
    EXPECT_EQ(segment_weights(200, joins, windows)[2], 1.0);
    EXPECT_EQ(segment_weights(5, {}, {}), std::vector<double>{1.0});
}

}  // namespace
}  // namespace phasefusion::compose
