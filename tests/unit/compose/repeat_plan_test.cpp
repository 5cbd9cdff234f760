// compose/repeat_plan.h against the thing it stands in for: a stack of replicate-padded
// convolutions with a nonlinearity between them, on integers so that equal inputs give equal
// outputs exactly. Decoding only the planned rows and reading each row from its source gives every
// row of decoding them all, for runs at the ends and in the middle, several runs, several radii.
#include "compose/repeat_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "core/error.h"

namespace phasefusion::compose {
namespace {

// `layers` convolutions of 2 r + 1 taps, radius layers * r; values stay in [0, 1e6).
std::vector<int64_t> toy_decode(const std::vector<int64_t>& x, int layers, int r) {
    std::vector<int64_t> a = x;
    const int n            = static_cast<int>(a.size());
    for (int l = 0; l < layers; ++l) {
        std::vector<int64_t> b(n);
        for (int t = 0; t < n; ++t) {
            int64_t s = 0;
            for (int j = -r; j <= r; ++j) s += (j + r + 1 + l) * a[std::clamp(t + j, 0, n - 1)];
            b[t] = (s * s + 7) % 999983;  // the nonlinearity between layers
        }
        a = std::move(b);
    }
    return a;
}

void expect_plan_reproduces_full_decode(int n, const std::vector<RepeatRun>& runs, int layers, int r,
                                        uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<int64_t> x(n);
    for (auto& v : x) v = rng() % 1000;
    for (const auto& run : runs)
        for (int m = run.begin + run.period; m < run.end; ++m) x[m] = x[m - run.period];
    const auto full = toy_decode(x, layers, r);
    const auto plan = plan_repeats(n, runs, layers * r);
    std::vector<int64_t> xs;
    for (int m : plan.decoded) xs.push_back(x[m]);
    const auto part = toy_decode(xs, layers, r);
    ASSERT_EQ(static_cast<int>(plan.source.size()), n);
    for (int m = 0; m < n; ++m) ASSERT_EQ(part[plan.source[m]], full[m]) << "row " << m << " of " << n;
    ASSERT_TRUE(std::is_sorted(plan.decoded.begin(), plan.decoded.end()));
}

TEST(RepeatPlan, DecodingThePlannedRowsGivesEveryRow) {
    expect_plan_reproduces_full_decode(2000, {{0, 2000, 36}}, 4, 2, 1);   // the whole clip periodic
    expect_plan_reproduces_full_decode(2000, {{23, 1977, 37}}, 4, 2, 2);  // ramps at both ends
    expect_plan_reproduces_full_decode(900, {{10, 400, 20}, {420, 890, 33}}, 3, 1, 3);  // two segments
    expect_plan_reproduces_full_decode(500, {{5, 480, 1}}, 4, 2, 4);                    // a period of one row
    expect_plan_reproduces_full_decode(300, {{0, 300, 7}}, 2, 3, 5);                    // a wider kernel
    expect_plan_reproduces_full_decode(60, {{0, 60, 36}}, 4, 2, 6);                     // too short to cut
}

TEST(RepeatPlan, ALongRunDecodesAboutOnePeriodAndItsEdges) {
    // 1960 rows, a 36-row walk between two ramps: the ramps, the source cycle and 2 radii each side.
    const auto plan = plan_repeats(1960, {{20, 1930, 36}}, 8);
    EXPECT_EQ(plan.decoded.size(), size_t{20 + 8 + 36 + 8 + 8 + 8 + 30});
    // Too short to leave a period out: every row.
    const auto all = plan_repeats(100, {{0, 100, 36}}, 8);
    ASSERT_EQ(all.decoded.size(), size_t{100});
    for (int m = 0; m < 100; ++m) EXPECT_EQ(all.source[m], m);
    EXPECT_THROW(plan_repeats(100, {{0, 101, 36}}, 8), Error);
    EXPECT_THROW(plan_repeats(100, {{0, 50, 0}}, 8), Error);
}

}  // namespace
}  // namespace phasefusion::compose
