// Any fps and tempo (supplement 2): which lattice of model times the decoder reads, and where each
// output frame lands on it.
#include "compose/frame_clock.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace phasefusion::compose {
namespace {

// Model time of output frame j as the plan reads it (exact lattice point, or between two).
double read_time(const LatticePlan& p, int j) {
    const auto& r = p.reads[j];
    return (1 - r.w1) * p.time_of(r.g0, r.m0) + r.w1 * p.time_of(r.g1, r.m1);
}

TEST(FrameClock, StepIsModelFramesPerOutputFrame) {
    EXPECT_DOUBLE_EQ((FrameClock{20, 1, 20}.step()), 1.0);
    EXPECT_DOUBLE_EQ((FrameClock{60, 1, 20}.step()), 1.0 / 3);
    EXPECT_DOUBLE_EQ((FrameClock{20, 2, 20}.step()), 2.0);
    EXPECT_DOUBLE_EQ((FrameClock{30, 0.5, 20}.step()), 1.0 / 3);
    EXPECT_THROW(validate_clock({0.5, 1, 20}), Error);
    EXPECT_THROW(validate_clock({241, 1, 20}), Error);
    EXPECT_THROW(validate_clock({20, 2.5, 20}), Error);
    EXPECT_THROW(validate_clock({20, NAN, 20}), Error);
    EXPECT_NO_THROW(validate_clock({1, 0.5, 20}));
}

TEST(FrameClock, TwentyFpsIsTheModelGridItself) {
    const auto p = plan_lattice(50, 1.0);
    EXPECT_EQ(p.density, 1);
    EXPECT_EQ(p.m_first, 0);
    EXPECT_EQ(p.n_m, 50);
    for (int j = 0; j < 50; ++j) {
        EXPECT_EQ(p.reads[j].g0, 0);
        EXPECT_EQ(p.reads[j].m0, j);
        EXPECT_EQ(p.reads[j].w1, 0.f);
    }
}

TEST(FrameClock, WholeRatiosLieOnTheLattice) {
    struct Case {
        double fps;
        int density;
    } cases[] = {{60, 3}, {24, 6}, {30, 3}, {40, 2}, {10, 1}, {1, 1}, {240, 12}};
    for (const auto& c : cases) {
        const double step = 20.0 / c.fps;
        const int n       = static_cast<int>(3 * c.fps) + 1;
        const auto p      = plan_lattice(n, step);
        EXPECT_EQ(p.density, c.density) << c.fps;
        for (int j = 0; j < n; ++j) {
            EXPECT_EQ(p.reads[j].w1, 0.f) << c.fps << " frame " << j;
            EXPECT_NEAR(read_time(p, j), j * step, 1e-9) << c.fps << " frame " << j;
            EXPECT_LT(p.reads[j].m0, p.n_m);
        }
    }
}

TEST(FrameClock, OtherRatiosInterpolateTheNearestTwoPoints) {
    const double step = 20.0 / 29.97;
    const auto p      = plan_lattice(300, step);
    EXPECT_EQ(p.density, 24);
    for (int j = 0; j < 300; ++j) {
        EXPECT_NEAR(read_time(p, j), j * step, 1e-5) << j;  // w1 is a float: 1e-7 of 1 / 24 frame, with room
        const auto& r = p.reads[j];
        EXPECT_GE(r.w1, 0.f);
        EXPECT_LT(r.w1, 1.f);
        // The two points are neighbours on the lattice: 1 / 24 model frame apart.
        EXPECT_NEAR(p.time_of(r.g1, r.m1) - p.time_of(r.g0, r.m0), 1.0 / 24, 1e-9) << j;
    }
}

TEST(FrameClock, ContextExtendsBothEnds) {
    const auto p = plan_lattice(10, 1.0, 0, 5);
    EXPECT_EQ(p.m_first, -5);
    EXPECT_EQ(p.n_m, 20);
    EXPECT_DOUBLE_EQ(p.time_of(0, 0), -5);
    EXPECT_DOUBLE_EQ(read_time(p, 0), 0);
    EXPECT_DOUBLE_EQ(read_time(p, 9), 9);
}

}  // namespace
}  // namespace phasefusion::compose
