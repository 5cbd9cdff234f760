// The nearest-clip metric on hand-built tracks whose distances are known: one or two joints moving
// along axes, so every per-frame distance is a whole number of centimetres (exact to ~1e-16 in double).
#include "eval/nearest_clip.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"

namespace phasefusion::eval {
namespace {

constexpr double kTol = 1e-12;

// n_joints joints; joint j at frame t is (f(t) + j, 0, 0) metres.
std::vector<float> rows(int n_frames, int n_joints, double (*f)(int)) {
    std::vector<float> r;
    for (int t = 0; t < n_frames; ++t)
        for (int j = 0; j < n_joints; ++j) r.insert(r.end(), {static_cast<float>(f(t) + j), 0.f, 0.f});
    return r;
}

TEST(NearestClip, FindsTheBestOffsetAndAveragesOverFramesAndJoints) {
    // The clip walks x = 0.5 t; the query is the clip's frames 3..6 shifted up by 0.25 m in y on
    // joint 0 only: the best offset is 3, where joint 0 is 0.25 off and joint 1 exact -> 0.125.
    auto clip  = rows(10, 2, [](int t) { return 0.5 * t; });
    auto query = rows(4, 2, [](int t) { return 0.5 * (t + 3); });
    for (int t = 0; t < 4; ++t) query[t * 6 + 1] = 0.25f;
    EXPECT_NEAR(aligned_distance(query, 4, clip, 10, 2, 100), 0.125, kTol);
    // A window of 2 frames compares only the query's first two: still offset 3.
    EXPECT_NEAR(aligned_distance(query, 4, clip, 10, 2, 2), 0.125, kTol);
}

TEST(NearestClip, OffsetByOneFrameCostsTheFrameStep) {
    // Query = clip frames 0..4 moved by +0.1 m (x): best offset 0 costs 0.1; nothing does better
    // since every other offset is at least one frame step (1 m) away.
    auto clip  = rows(5, 1, [](int t) { return 1.0 * t; });
    auto query = rows(5, 1, [](int t) { return 1.0 * t + 0.1; });
    EXPECT_NEAR(aligned_distance(query, 5, clip, 5, 1, 5), 0.1, 1e-6);  // float inputs: 0.1f
}

TEST(NearestClip, MiddleFramesSkipTheQuerysLeadIn) {
    // The query's frames 0..1 are far away (10 m), its frames 2..5 equal clip frames 0..3.
    auto clip  = rows(4, 1, [](int t) { return 1.0 * t; });
    auto query = rows(6, 1, [](int t) { return t < 2 ? 10.0 : 1.0 * (t - 2); });
    // First 4 frames: offset 0 gives |10-0| + |10-1| + |0-2| + |1-3| = 23 over 4 -> 5.75.
    EXPECT_NEAR(aligned_distance(query, 6, clip, 4, 1, 4, QueryFrames::First), 5.75, kTol);
    // Middle 4 (offset (6 - 4) / 2 = 1): frames 1..4 = 10, 0, 1, 2 against 0..3 -> (10 + 1 + 1 + 1) / 4.
    EXPECT_NEAR(aligned_distance(query, 6, clip, 4, 1, 4, QueryFrames::Middle), 3.25, kTol);
}

TEST(NearestClip, EuclideanPerJoint) {
    // A 3-4-5 triangle: one joint off by (0.3, 0.4, 0) in every frame -> 0.5.
    std::vector<float> a = {0, 0, 0, 0, 0, 0}, b = {0.3f, 0.4f, 0, 0.3f, 0.4f, 0};
    EXPECT_NEAR(aligned_distance(a, 2, b, 2, 1, 2), 0.5, 1e-7);
}

TEST(NearestClip, RejectsBadSizes) {
    std::vector<float> a(6), b(5);
    EXPECT_THROW(aligned_distance(a, 2, b, 2, 1, 2), Error);
    EXPECT_THROW(aligned_distance(a, 2, a, 2, 1, 0), Error);
}

TEST(NearestClip, RicRowsTakeTheRootRelativeSlice) {
    const motion::HmlLayout L(22);
    motion::FeatureFrames f(2, L.dim);
    for (int t = 0; t < 2; ++t)
        for (int k = 0; k < L.dim; ++k) f.row(t)[k] = static_cast<float>(1000 * t + k);
    const auto r = ric_rows(f, L);
    ASSERT_EQ(r.size(), 2u * 63);
    EXPECT_EQ(r[0], static_cast<float>(L.ric.begin));
    EXPECT_EQ(r[63 + 62], static_cast<float>(1000 + L.ric.begin + 62));
}

}  // namespace
}  // namespace phasefusion::eval
