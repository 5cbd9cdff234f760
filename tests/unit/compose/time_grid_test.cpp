// The time grid of phase repetition (paper 3.4): a lead-in ramp, whole cycles, a lead-out ramp, and
// how short clips give up the ramps before the period. Known layouts first, then the contract
// checked over a sweep of lengths, periods and ramps.
#include "compose/time_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace phasefusion::compose {
namespace {

constexpr double kTol = 1e-5;  // k is stored as float: for values up to about 100

// Float's relative precision, with room, for k values of any size (a sweep reaches k = 700).
double tol(double expected) {
    return 1e-6 * std::max(1.0, std::abs(expected));
}

SegmentTiming timing(double period, double lead_in, double lead_out) {
    SegmentTiming t;
    t.period   = period;
    t.lead_in  = lead_in;
    t.lead_out = lead_out;
    return t;
}

TEST(TimeGrid, OneFrameIsTheStartOfACycle) {
    TimeGrid g = plan_time_grid(1, timing(30, 12, 9));
    EXPECT_EQ(g.k, (std::vector<float>{0.f}));
    EXPECT_EQ(g.periodic, (std::vector<uint8_t>{1}));
    EXPECT_EQ(g.ts, 0);
    EXPECT_EQ(g.te, 0);
    EXPECT_EQ(g.n_cycles, 0);
    EXPECT_EQ(g.period, 30);
}

TEST(TimeGrid, LongClipHasRampsAroundWholeCycles) {
    const int n = 2000, last = n - 1;
    TimeGrid g = plan_time_grid(n, timing(30, 12, 9));
    ASSERT_EQ(g.k.size(), size_t{n});
    ASSERT_EQ(g.periodic.size(), size_t{n});
    // 1999 - 12 - 9 = 1978 frames hold 65 whole cycles of 30 (1950 frames); the 28 left over
    // lengthen the ramps.
    EXPECT_EQ(g.n_cycles, 65);
    EXPECT_EQ(g.te - g.ts, 1950);
    EXPECT_NEAR(g.period, 30, 1e-9);
    EXPECT_GE(g.ts, 12);
    EXPECT_GE(last - g.te, 9);
    EXPECT_EQ((g.ts - 12) + (last - g.te - 9), 28);
    // The ramps start and end at k = 0 ...
    EXPECT_EQ(g.k[0], 0.f);
    EXPECT_EQ(g.k[last], 0.f);
    // ... the lead-in rises monotonically towards 1 (k = t / ts, eq. 3) ...
    for (int t = 1; t < g.ts; ++t) {
        EXPECT_GT(g.k[t], g.k[t - 1]) << t;
        EXPECT_NEAR(g.k[t], static_cast<double>(t) / g.ts, kTol) << t;
    }
    EXPECT_LT(g.k[g.ts - 1], 1.f);
    // ... the periodic part starts at 0 and ends on a whole cycle (k = n_cycles) ...
    EXPECT_EQ(g.k[g.ts], 0.f);
    EXPECT_NEAR(g.k[g.te], 65, kTol);
    for (int c = 0; c <= 65; ++c) EXPECT_NEAR(g.k[g.ts + 30 * c], c, kTol) << "cycle " << c;
    for (int t = g.ts; t <= g.te; ++t) EXPECT_NEAR(g.k[t], (t - g.ts) / 30.0, kTol) << t;
    // ... and the lead-out falls monotonically from below 1 to 0 on the last frame.
    EXPECT_LT(g.k[g.te + 1], 1.f);
    for (int t = g.te + 2; t <= last; ++t) EXPECT_LT(g.k[t], g.k[t - 1]) << t;
    for (int t = 0; t < n; ++t) EXPECT_EQ(g.periodic[t], t >= g.ts && t <= g.te ? 1 : 0) << t;
}

TEST(TimeGrid, WithoutLeadOutCyclesRunToTheLastFrameAtTheGivenPeriod) {
    const int n = 500, last = n - 1;
    for (double lead_out : {0.0, 0.3}) {  // 0.3 frames rounds to no lead-out
        SCOPED_TRACE(lead_out);
        TimeGrid g = plan_time_grid(n, timing(29.7, 10, lead_out));
        EXPECT_EQ(g.ts, 10);
        EXPECT_EQ(g.te, last);
        EXPECT_EQ(g.n_cycles, 0);
        EXPECT_EQ(g.period, 29.7);
        for (int t = g.ts; t <= last; ++t) EXPECT_NEAR(g.k[t], (t - 10) / 29.7, kTol) << t;
        EXPECT_NEAR(g.k[last], 489 / 29.7, kTol);
        for (int t = 0; t < 10; ++t) EXPECT_NEAR(g.k[t], t / 10.0, kTol) << t;
    }
}

TEST(TimeGrid, ShortClipShrinksTheRampsButKeepsThePeriod) {
    // Fewer frames than lead-in + period + lead-out: the ramps shrink, one whole cycle stays.
    struct Case {
        int n;
        double period, lead_in, lead_out;
    };
    for (const Case& c :
         {Case{45, 30, 12, 9}, Case{60, 30, 20, 20}, Case{50, 30, 15, 15}, Case{41, 20, 30, 10}}) {
        SCOPED_TRACE(::testing::Message() << "n " << c.n << " period " << c.period << " lead-in " << c.lead_in
                                          << " lead-out " << c.lead_out);
        const int last = c.n - 1;
        ASSERT_LT(last, c.lead_in + c.period + c.lead_out);
        TimeGrid g = plan_time_grid(c.n, timing(c.period, c.lead_in, c.lead_out));
        EXPECT_EQ(g.n_cycles, 1);
        EXPECT_EQ(g.period, c.period);
        EXPECT_EQ(g.te - g.ts, static_cast<int>(c.period));
        EXPECT_GT(g.ts, 0);
        EXPECT_LT(g.ts, c.lead_in);
        EXPECT_GT(last - g.te, 0);
        EXPECT_LT(last - g.te, c.lead_out);
        EXPECT_NEAR(g.k[g.te], 1, kTol);
        EXPECT_EQ(g.k[last], 0.f);
    }
}

TEST(TimeGrid, ClipShorterThanOnePeriodHasNoRamps) {
    for (int n : {2, 20, 31}) {
        SCOPED_TRACE(n);
        TimeGrid g = plan_time_grid(n, timing(30, 5, 5));
        EXPECT_EQ(g.ts, 0);
        EXPECT_EQ(g.te, n - 1);
        EXPECT_EQ(g.n_cycles, 0);
        EXPECT_EQ(g.period, 30);
        for (int t = 0; t < n; ++t) {
            EXPECT_NEAR(g.k[t], t / 30.0, kTol) << t;
            EXPECT_EQ(g.periodic[t], 1) << t;
        }
    }
}

TEST(TimeGrid, BadInputThrowsBadInputNamingTheField) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto field_of    = [](int n, SegmentTiming t) {
        try {
            plan_time_grid(n, t);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
            return e.where().field;
        }
        return std::string("no error");
    };
    EXPECT_EQ(field_of(0, timing(30, 0, 0)), "frames");
    EXPECT_EQ(field_of(-3, timing(30, 0, 0)), "frames");
    EXPECT_EQ(field_of(100, timing(0.5, 0, 0)), "period");
    EXPECT_EQ(field_of(100, timing(0, 0, 0)), "period");
    EXPECT_EQ(field_of(100, timing(-30, 0, 0)), "period");
    EXPECT_EQ(field_of(100, timing(nan, 0, 0)), "period");
    EXPECT_EQ(field_of(100, timing(inf, 0, 0)), "period");
    EXPECT_EQ(field_of(100, timing(1, 0, 0)), "no error");  // the smallest period allowed
}

// The whole contract for one grid; fatal failures stop the sweep at the first bad case.
void check_grid(int n, const SegmentTiming& tm) {
    const TimeGrid g = plan_time_grid(n, tm);
    const int last   = n - 1;
    const double P   = tm.period;
    ASSERT_EQ(g.k.size(), size_t(n));
    ASSERT_EQ(g.periodic.size(), size_t(n));
    ASSERT_LE(0, g.ts);
    ASSERT_LE(g.ts, g.te);
    ASSERT_LE(g.te, last);
    for (int t = 0; t < n; ++t) {
        ASSERT_EQ(g.periodic[t], t >= g.ts && t <= g.te ? 1 : 0) << "frame " << t;
        ASSERT_TRUE(std::isfinite(g.k[t])) << "frame " << t;
        ASSERT_GE(g.k[t], 0.f) << "frame " << t;
    }
    // Lead-in: k = t / ts, rising from 0, below 1.
    for (int t = 0; t < g.ts; ++t) {
        ASSERT_NEAR(g.k[t], static_cast<double>(t) / g.ts, tol(1)) << "frame " << t;
        ASSERT_LT(g.k[t], 1.f) << "frame " << t;
        if (t > 0) {
            ASSERT_GT(g.k[t], g.k[t - 1]) << "frame " << t;
        }
    }
    // Periodic part: k = (t - ts) / period, from 0.
    ASSERT_EQ(g.k[g.ts], 0.f);
    for (int t = g.ts; t <= g.te; ++t)
        ASSERT_NEAR(g.k[t], (t - g.ts) / g.period, tol((t - g.ts) / g.period)) << "frame " << t;
    if (g.n_cycles > 0) {
        // Whole cycles, ending where the lead-out starts, at a period within rounding of the given one.
        ASSERT_LT(g.te, last);
        ASSERT_NEAR(g.period * g.n_cycles, g.te - g.ts, 1e-9);
        ASSERT_NEAR(g.k[g.te], g.n_cycles, tol(g.n_cycles));
        ASSERT_LE(std::abs(g.period - P), 0.5 / g.n_cycles + 1e-9) << "period used " << g.period;
        for (int t = g.te + 1; t <= last; ++t) {
            ASSERT_NEAR(g.k[t], static_cast<double>(last - t) / (last - g.te), tol(1)) << "frame " << t;
            ASSERT_LT(g.k[t], 1.f) << "frame " << t;
            if (t > g.te + 1) {
                ASSERT_LT(g.k[t], g.k[t - 1]) << "frame " << t;
            }
        }
        ASSERT_EQ(g.k[last], 0.f);
        for (int t = g.ts; t <= g.te; ++t) ASSERT_LE(g.k[t], g.n_cycles + tol(g.n_cycles)) << "frame " << t;
    } else {
        // Open: cycles at exactly the given period up to the last frame.
        ASSERT_EQ(g.te, last);
        ASSERT_EQ(g.period, P);
        for (int t = g.ts; t <= g.te; ++t)
            ASSERT_LE(g.k[t], (last - g.ts) / P + tol((last - g.ts) / P)) << "frame " << t;
    }
    // Room for the ramps and two frames more, and a lead-out of a frame or more: it is not dropped.
    if (tm.lead_out >= 1 && last >= tm.lead_in + P + tm.lead_out + 2) {
        ASSERT_GT(g.n_cycles, 0);
    }
    // Not shrunk: the ramps are at least as long as asked (to the frame), and the middle holds as
    // many cycles as fit, so what the ramps got beyond that is under one period (plus rounding).
    if (g.n_cycles > 0 && last >= tm.lead_in + P + tm.lead_out) {
        ASSERT_GE(g.ts, std::floor(tm.lead_in));
        ASSERT_GE(last - g.te, std::floor(tm.lead_out));
        ASSERT_LT((g.ts - std::floor(tm.lead_in)) + (last - g.te - std::floor(tm.lead_out)), P + 3);
    }
    // No more than one period long: no ramps at all, the start of one cycle.
    if (last <= P) {
        ASSERT_EQ(g.ts, 0);
        ASSERT_EQ(g.te, last);
        ASSERT_EQ(g.n_cycles, 0);
    }
}

TEST(TimeGrid, ContractHoldsOverLengthsPeriodsAndRamps) {
    int n_grids = 0;
    for (int n : {1, 2, 3, 5, 10, 29, 30, 31, 32, 45, 60, 61, 100, 257, 1000})
        for (double period : {1.0, 1.5, 7.0, 29.5, 29.7, 30.0, 64.3, 200.0})
            for (double lead_in : {0.0, 0.3, 0.5, 4.0, 12.5, 20.0, 40.0, 500.0})
                for (double lead_out : {0.0, 0.3, 0.5, 4.0, 12.5, 20.0, 40.0, 500.0}) {
                    SCOPED_TRACE(::testing::Message() << "n " << n << " period " << period << " lead-in "
                                                      << lead_in << " lead-out " << lead_out);
                    check_grid(n, timing(period, lead_in, lead_out));
                    if (::testing::Test::HasFatalFailure()) return;
                    ++n_grids;
                }
    EXPECT_EQ(n_grids, 15 * 8 * 8 * 8);
}

// Between and beyond frames: exactly the stored values at integers, the piece's formula between
// them, and the first or last piece continued outside the clip.
TEST(TimeGrid, AnyTimeMatchesTheGridAndContinuesItsEnds) {
    const TimeGrid g = plan_time_grid(100, timing(30, 10, 12));
    for (int t = 0; t < 100; ++t) {
        const auto p = time_grid_at(g, t);
        EXPECT_EQ(p.k, g.k[t]) << t;
        EXPECT_EQ(p.periodic, g.periodic[t] != 0) << t;
    }
    EXPECT_NEAR(time_grid_at(g, g.ts + 0.5 * g.period).k, 0.5, kTol);
    EXPECT_TRUE(time_grid_at(g, g.ts + 0.5).periodic);
    EXPECT_NEAR(time_grid_at(g, 0.5 * g.ts).k, 0.5, kTol);
    EXPECT_NEAR(time_grid_at(g, -g.ts).k, -1.0, kTol);             // the lead-in ramp continued
    EXPECT_NEAR(time_grid_at(g, 99 + (99 - g.te)).k, -1.0, kTol);  // the lead-out ramp continued
    // Open cycles run on past the last frame, and back before frame 0 when there is no lead-in.
    const TimeGrid open = plan_time_grid(100, timing(30, 0, 0));
    EXPECT_TRUE(time_grid_at(open, 130).periodic);
    EXPECT_NEAR(time_grid_at(open, 130).k, 130 / open.period, tol(130 / open.period));
    EXPECT_NEAR(time_grid_at(open, -15).k, -15 / open.period, kTol);
    EXPECT_TRUE(time_grid_at(open, -15).periodic);
}

TEST(TimeGrid, LoopIsAllCycleWithFrameNStartingTheNext) {
    const TimeGrid g = loop_time_grid(90, 30);
    EXPECT_EQ(g.ts, 0);
    EXPECT_EQ(g.te, 89);
    EXPECT_EQ(g.n_cycles, 3);
    for (int t = 0; t < 90; ++t) {
        EXPECT_TRUE(g.periodic[t]);
        EXPECT_NEAR(g.k[t], t / 30.0, kTol);
    }
    EXPECT_NEAR(time_grid_at(g, 90).k, 3.0, kTol);
    EXPECT_TRUE(time_grid_at(g, 90).periodic);
    EXPECT_THROW(loop_time_grid(0, 30), Error);
    EXPECT_THROW(loop_time_grid(10, 0.5), Error);
}

}  // namespace
}  // namespace phasefusion::compose
