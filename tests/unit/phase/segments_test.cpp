#include "phase/segments.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::phase {
namespace {

// 100 frames: a still rest pose (the origin, not a pose of the cycle) for frames 0..14 and 85..99,
// and d_i = (cos(2 pi i / 20), sin(2 pi i / 20)) for frames 15..84: 70 frames, 3.5 periods.
constexpr int kFrames = 100, kLeadIn = 15, kLeadOut = 15, kPeriod = 20;

std::vector<double> periodic_with_rest(int n_frames = kFrames) {
    std::vector<double> d(static_cast<size_t>(n_frames) * 2, 0.0);
    for (int i = kLeadIn; i < n_frames - kLeadOut; ++i) {
        d[2 * i]     = std::cos(2 * std::numbers::pi * i / kPeriod);
        d[2 * i + 1] = std::sin(2 * std::numbers::pi * i / kPeriod);
    }
    return d;
}

bool inside_periodic_part(const Segment& s) {
    return s.ts >= kLeadIn && s.te < kFrames - kLeadOut;
}

TEST(Segments, BestPairSpansWholePeriodsInsideThePeriodicPart) {
    const std::vector<Segment> pool = find_segments(periodic_with_rest(), kFrames, 2, SegmentConfig{});
    ASSERT_FALSE(pool.empty());
    const Segment& best = pool.front();
    EXPECT_TRUE(inside_periodic_part(best)) << best.ts << ".." << best.te;
    EXPECT_EQ(best.te - best.ts, 3 * kPeriod)
        << best.ts << ".." << best.te;  // the most whole periods that fit
    // Half the pairs are rest-to-cycle (distance 1) or shorter chords, so the median scale is 1 and
    // the cost is 0 - 60/99 - 0.5 * 1.
    EXPECT_NEAR(best.cost, -60.0 / 99 - 0.5, 1e-9);
}

TEST(Segments, ThirdTermExcludesTheLeadOut) {
    // Without eq. 1's third term the rest-to-rest pair (0, T-1) is a "perfect circle" of full
    // length; with it (as the paper writes it, subtracted) the lead-out is excluded.
    SegmentConfig config;
    config.lambda3                  = 0;
    const std::vector<Segment> pool = find_segments(periodic_with_rest(), kFrames, 2, config);
    ASSERT_FALSE(pool.empty());
    EXPECT_EQ(pool.front().ts, 0);
    EXPECT_EQ(pool.front().te, kFrames - 1);
    EXPECT_NEAR(pool.front().cost, -1.0, 1e-12);
}

TEST(Segments, PoolIsSortedSeparatedAndLongEnough) {
    SegmentConfig config;
    config.pool_size                = 8;
    config.min_length               = 25;
    config.min_separation           = 4;
    const std::vector<Segment> pool = find_segments(periodic_with_rest(), kFrames, 2, config);
    ASSERT_EQ(pool.size(), 8u);
    for (size_t i = 0; i < pool.size(); ++i) {
        EXPECT_GE(pool[i].te - pool[i].ts, config.min_length);
        EXPECT_GE(pool[i].ts, 0);
        EXPECT_LT(pool[i].te, kFrames);
        if (i > 0) {
            EXPECT_LE(pool[i - 1].cost, pool[i].cost) << "entry " << i;
        }
        for (size_t j = 0; j < i; ++j)
            EXPECT_TRUE(std::abs(pool[i].ts - pool[j].ts) >= 4 || std::abs(pool[i].te - pool[j].te) >= 4)
                << "entries " << j << " and " << i << ": (" << pool[j].ts << ", " << pool[j].te << ") and ("
                << pool[i].ts << ", " << pool[i].te << ")";
    }
    // Without separation the neighbours of the best pair crowd the pool.
    config.min_separation              = 0;
    const std::vector<Segment> crowded = find_segments(periodic_with_rest(), kFrames, 2, config);
    bool any_close                     = false;
    for (size_t i = 1; i < crowded.size(); ++i)
        any_close = any_close || (std::abs(crowded[i].ts - crowded[0].ts) < 4 &&
                                  std::abs(crowded[i].te - crowded[0].te) < 4);
    EXPECT_TRUE(any_close);
}

TEST(Segments, MinLengthIsRespected) {
    // Whole periods of 20 frames are cheapest, but 61 frames are required: the best pair is longer.
    SegmentConfig config;
    config.min_length               = 61;
    const std::vector<Segment> pool = find_segments(periodic_with_rest(), kFrames, 2, config);
    ASSERT_FALSE(pool.empty());
    for (const Segment& s : pool) EXPECT_GE(s.te - s.ts, 61);
}

TEST(Segments, ShortClipGivesTheWholeClip) {
    const std::vector<double> d     = {0, 1, 2, 3, 4};  // 5 frames, 1 column
    const std::vector<Segment> pool = find_segments(d, 5, 1, SegmentConfig{});
    ASSERT_EQ(pool.size(), 1u);
    EXPECT_EQ(pool[0].ts, 0);
    EXPECT_EQ(pool[0].te, 4);
    // Median of the pair distances {1,1,1,1,2,2,2,3,3,4} is 2: cost = 4/2 - 1 - 0.5 * 0.
    EXPECT_NEAR(pool[0].cost, 1.0, 1e-12);
}

TEST(Segments, DistanceMatrixAndMedian) {
    const std::vector<double> d        = {0, 0, 3, 4, 6, 8};  // 3 frames of 2 columns
    const std::vector<double> dist     = distance_matrix(d, 3, 2);
    const std::vector<double> expected = {0, 5, 10, 5, 0, 5, 10, 5, 0};
    ASSERT_EQ(dist.size(), 9u);
    for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(dist[i], expected[i], 1e-12) << i;
    EXPECT_NEAR(median_pair_distance(dist, 3), 5.0, 1e-12);
    // Mostly still: the median of the non-zero distances.
    const std::vector<double> still = distance_matrix({0, 0, 0, 0, 2}, 5, 1);
    EXPECT_NEAR(median_pair_distance(still, 5), 2.0, 1e-12);
    EXPECT_EQ(median_pair_distance(distance_matrix({1, 1, 1}, 3, 1), 3), 1.0);
}

TEST(Segments, ScaleFree) {
    std::vector<double> big = periodic_with_rest();
    for (double& v : big) v *= 1000;
    const std::vector<Segment> a = find_segments(periodic_with_rest(), kFrames, 2, SegmentConfig{});
    const std::vector<Segment> b = find_segments(big, kFrames, 2, SegmentConfig{});
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].ts, b[i].ts);
        EXPECT_EQ(a[i].te, b[i].te);
        EXPECT_NEAR(a[i].cost, b[i].cost, 1e-9);
    }
}

bool throws_bad_input(const std::function<void()>& f, const std::string& field = "") {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_TRUE(field.empty() || e.where().field == field) << e.what();
        return e.kind() == ErrorKind::BadInput;
    }
    return false;
}

TEST(Segments, DegenerateInputs) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(throws_bad_input([] { find_segments({0.5}, 1, 1, SegmentConfig{}); }, "n_frames"));
    EXPECT_TRUE(throws_bad_input([] { find_segments({}, 5, 0, SegmentConfig{}); }, "dim"));
    EXPECT_TRUE(throws_bad_input([] { find_segments({1, 2, 3}, 2, 2, SegmentConfig{}); }, "d"));
    EXPECT_TRUE(throws_bad_input(
        [&] {
            find_segments({1, 2, nan, 4}, 2, 2, SegmentConfig{});
        },
        "d[frame 1, column 0]"));
    EXPECT_TRUE(throws_bad_input([] { find_segments_from_distances({0, -1, -1, 0}, 2, SegmentConfig{}); }));
    SegmentConfig config;
    config.lambda2 = -1;
    EXPECT_TRUE(throws_bad_input([&] { find_segments({1, 2}, 2, 1, config); }, "lambda2"));
    config           = SegmentConfig{};
    config.pool_size = 0;
    EXPECT_TRUE(throws_bad_input([&] { config.validate(); }, "pool_size"));
    config            = SegmentConfig{};
    config.min_length = 0;
    EXPECT_TRUE(throws_bad_input([&] { config.validate(); }, "min_length"));
    config                = SegmentConfig{};
    config.min_separation = -1;
    EXPECT_TRUE(throws_bad_input([&] { config.validate(); }, "min_separation"));
    config         = SegmentConfig{};
    config.lambda1 = nan;
    EXPECT_TRUE(throws_bad_input([&] { config.validate(); }, "lambda1"));
    EXPECT_NO_THROW(SegmentConfig{}.validate());
}

TEST(PoseEmbedding, UsesTheNormalisedPoseSlices) {
    const motion::HmlLayout layout(22);
    motion::FeatureFrames frames(3, layout.dim);
    std::vector<float> mean(layout.dim, 1.0f), stdev(layout.dim, 2.0f);
    for (int t = 0; t < 3; ++t)
        for (int c = 0; c < layout.dim; ++c) frames.row(t)[c] = static_cast<float>(100 * t + c);
    const std::vector<double> d = pose_embedding(frames, mean, stdev);
    const int dim               = pose_embedding_dim(layout.dim);
    ASSERT_EQ(dim, layout.ric.size + layout.rot6d.size + layout.local_velocity.size);
    ASSERT_EQ(dim, 255);
    ASSERT_EQ(d.size(), static_cast<size_t>(3 * dim));
    // Frame 2: the first ric column, the first rot6d column and the last local_velocity column.
    const size_t row = 2 * static_cast<size_t>(dim);
    EXPECT_DOUBLE_EQ(d[row], (200.0 + layout.ric.begin - 1) / 2);
    EXPECT_DOUBLE_EQ(d[row + layout.ric.size], (200.0 + layout.rot6d.begin - 1) / 2);
    EXPECT_DOUBLE_EQ(d[row + dim - 1], (200.0 + layout.local_velocity.end() - 1 - 1) / 2);
    // Root and contact columns do not matter.
    frames.row(1)[layout.root_y.begin]       = 1e6f;
    frames.row(1)[layout.foot_contact.begin] = -1e6f;
    EXPECT_EQ(pose_embedding(frames, mean, stdev), d);
    EXPECT_EQ(pose_embedding_dim(251), 20 * 3 + 20 * 6 + 21 * 3);
}

TEST(PoseEmbedding, BadInputs) {
    const motion::HmlLayout layout(22);
    motion::FeatureFrames frames(4, layout.dim);
    const std::vector<float> mean(layout.dim, 0.0f), stdev(layout.dim, 1.0f);
    EXPECT_NO_THROW(pose_embedding(frames, mean, stdev));
    EXPECT_TRUE(throws_bad_input([&] { pose_embedding(motion::FeatureFrames(4, 100), mean, stdev); }, "dim"));
    EXPECT_TRUE(
        throws_bad_input([&] { pose_embedding(frames, std::vector<float>(10), stdev); }, "stats_mean"));
    std::vector<float> zero_std  = stdev;
    zero_std[layout.rot6d.begin] = 0;
    EXPECT_TRUE(throws_bad_input([&] { pose_embedding(frames, mean, zero_std); }, "stats_std rot6d[0]"));
    frames.row(2)[layout.ric.begin + 4] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(throws_bad_input([&] { pose_embedding(frames, mean, stdev); }, "ric[4], frame 2"));
}

TEST(ResampleSegment, LinearInterpolationChannelMajor) {
    // Two channels: c0 = t, c1 = 10 t. Frames [2, 6] to 5 samples land on whole frames 2..6; to 3
    // samples on 2, 4, 6; to 9 samples on halves (exact in float).
    motion::FeatureFrames f(8, 2);
    for (int t = 0; t < 8; ++t) f.row(t)[0] = static_cast<float>(t), f.row(t)[1] = static_cast<float>(10 * t);
    const auto five = resample_segment(f, 2, 6, 5);
    ASSERT_EQ(five.size(), 10u);
    for (int l = 0; l < 5; ++l) {
        EXPECT_EQ(five[l], static_cast<float>(2 + l));             // channel 0
        EXPECT_EQ(five[5 + l], static_cast<float>(10 * (2 + l)));  // channel 1
    }
    const auto nine = resample_segment(f, 2, 6, 9);
    for (int l = 0; l < 9; ++l) EXPECT_FLOAT_EQ(nine[l], 2.0f + 0.5f * static_cast<float>(l));
    EXPECT_THROW(resample_segment(f, 6, 6, 5), Error);
    EXPECT_THROW(resample_segment(f, 2, 8, 5), Error);
    EXPECT_THROW(resample_segment(f, 2, 6, 1), Error);
}

}  // namespace
}  // namespace phasefusion::phase
