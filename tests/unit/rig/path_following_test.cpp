// Path following (rig/floor_path.h, rig/path_following.h): the curve keeps the path's ends and
// first direction and stays near its corners; a figure gliding straight ahead is laid along a path,
// facing its tangent, at the given times when there are some, its bones untouched.
#include "rig/path_following.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "motion/facing.h"
#include "rig/floor_path.h"
#include "rig_test_motion.h"

namespace phasefusion::rig {
namespace {

constexpr double kFps = 20;

std::vector<FloorPoint> square() {
    return {{0, 0}, {0, 4}, {4, 4}, {4, 0}, {0, 0}};
}

motion::JointPositions walker(int n, double metres_per_frame) {
    return motion::forward_kinematics(testing::gliding_figure(n, metres_per_frame, 0.0),
                                      motion::t2m_skeleton());
}

double angle_gap(double a, double b) {
    return std::abs(std::remainder(a - b, 2 * M_PI));
}

TEST(FloorCurve, AStraightLineStaysThatLineWithItsLengthAndHeading) {
    const std::vector<FloorPoint> line = {{1, 1}, {4, 5}};
    const FloorCurve c                 = FloorCurve::from_points(line);
    EXPECT_NEAR(c.length(), 5.0, 1e-9);
    for (double u : {0.0, 1.0, 2.5, 5.0}) {
        const FloorPoint p = c.at(u);
        EXPECT_NEAR(p.x, 1 + 0.6 * u, 1e-9);
        EXPECT_NEAR(p.z, 1 + 0.8 * u, 1e-9);
        EXPECT_NEAR(c.heading_at(u), std::atan2(3.0, 4.0), 1e-9);
    }
    EXPECT_NEAR(c.vertex_arc(1), 5.0, 1e-9);
}

TEST(FloorCurve, CornersAreRoundedWithinTenCentimetresAndTheEndsStay) {
    const auto pts     = square();
    const FloorCurve c = FloorCurve::from_points(pts);
    const FloorPoint s = c.at(0), e = c.at(c.length());
    EXPECT_NEAR(s.x, 0, 1e-9);
    EXPECT_NEAR(s.z, 0, 1e-9);
    EXPECT_NEAR(e.x, 0, 1e-9);
    EXPECT_NEAR(e.z, 0, 1e-9);
    EXPECT_NEAR(c.heading_at(0), 0.0, 1e-6);  // along +Z, towards the second point
    double worst = 0;
    for (double u = 0; u <= c.length(); u += 0.01)
        worst = std::max(worst, distance_to_polyline(c.at(u), pts));
    EXPECT_LT(worst, 0.1);
    EXPECT_GT(worst, 0.02);  // rounded, not sharp
    // Three right turns of -90 degrees each: the unwrapped heading ends 3 quarter turns on.
    EXPECT_NEAR(c.heading_at(c.length()), c.heading_at(0) + 1.5 * M_PI, 0.02);
    for (size_t i = 1; i < pts.size(); ++i) EXPECT_GT(c.vertex_arc(i), c.vertex_arc(i - 1));
}

TEST(FloorCurve, RepeatedPointsAreRefusedByName) {
    const std::vector<FloorPoint> pts = {{0, 0}, {1, 0}, {1, 0}};
    try {
        (void)FloorCurve::from_points(pts);
        FAIL() << "accepted a repeated point";
    } catch (const Error& e) {
        EXPECT_EQ(e.where().field, "points[2]");
    }
}

TEST(PathFollowing, AWalkerFollowsASquareFacingItsTangent) {
    const motion::JointPositions w = walker(300, 0.06);  // 1.2 m/s, 15 s, 17.9 m
    const auto pts                 = square();
    const FloorCurve c             = FloorCurve::from_points(pts);
    const motion::JointPositions p = follow_path(w, kFps, c);
    ASSERT_EQ(p.n_frames, w.n_frames);
    double worst = 0;
    for (int t = 0; t < p.n_frames; ++t) {
        const motion::Vec3 r = p.at(t, 0);
        worst                = std::max(worst, distance_to_polyline({r.x, r.z}, pts));
        EXPECT_NEAR(r.y, w.at(t, 0).y, 1e-12);
        for (int j = 1; j < 22; ++j)
            ASSERT_NEAR(testing::bone_length(p, t, j), testing::bone_length(w, t, j), 1e-9) << t << " " << j;
    }
    EXPECT_LT(worst, 0.1);
    EXPECT_NEAR(p.at(0, 0).x, 0, 1e-6);
    EXPECT_NEAR(p.at(0, 0).z, 0, 1e-6);
    EXPECT_NEAR(p.at(p.n_frames - 1, 0).x, 0, 1e-6);
    EXPECT_NEAR(p.at(p.n_frames - 1, 0).z, 0, 1e-6);
    // The walker faced +Z walking +Z; on the path it faces the way it goes.
    const std::vector<double> before = motion::facing_angles(w.xyz, w.n_frames, 22);
    const std::vector<double> after  = motion::facing_angles(p.xyz, p.n_frames, 22);
    for (int t : {0, 40, 100, 160, 220, 299}) {
        const double u = c.length() * t / (p.n_frames - 1.0);
        EXPECT_LT(angle_gap(after[t] - before[t], c.heading_at(u) - c.heading_at(0)), 0.05) << t;
    }
}

TEST(PathFollowing, GivenTimesPutTheFigureAtEachPointOnTime) {
    const motion::JointPositions w  = walker(241, 0.06);
    const auto pts                  = square();
    const FloorCurve c              = FloorCurve::from_points(pts);
    const std::vector<double> times = {0, 2, 6, 8, 12};  // 4 m in 2 s, then 4 m in 4 s, ...
    const motion::JointPositions p  = follow_path(w, kFps, c, times);
    for (size_t i = 0; i < pts.size(); ++i) {
        const int t          = static_cast<int>(std::lround(times[i] * kFps));
        const FloorPoint at  = c.at(c.vertex_arc(i));
        const motion::Vec3 r = p.at(t, 0);
        EXPECT_NEAR(r.x, at.x, 0.01) << i;
        EXPECT_NEAR(r.z, at.z, 0.01) << i;
    }
    // Half the speed on the side given twice the time.
    auto speed = [&](int t0, int t1) {
        double d = 0;
        for (int t = t0 + 1; t <= t1; ++t)
            d += std::hypot(p.at(t, 0).x - p.at(t - 1, 0).x, p.at(t, 0).z - p.at(t - 1, 0).z);
        return d / ((t1 - t0) / kFps);
    };
    EXPECT_NEAR(speed(50, 110) / speed(8, 32), 0.5, 0.05);
}

TEST(PathFollowing, AStandingFigureHasNoTravelAndItsBodysHeading) {
    const motion::JointPositions still = walker(40, 0.0);
    const RootTravel r                 = measure_travel(still, kFps);
    EXPECT_NEAR(r.length(), 0.0, 1e-12);
    // gliding_figure faces +Z.
    for (double h : r.heading) EXPECT_NEAR(std::remainder(h, 2 * M_PI), 0.0, 1e-9);
}

TEST(FloorCurve, ArrivalPointsLeaveTowardsTheSpotAndArriveAlongTheHeading) {
    const std::vector<FloorPoint> pts = arrival_points({0, 0}, {3, 4}, M_PI / 2);
    const FloorCurve c                = FloorCurve::from_points(pts);
    EXPECT_NEAR(c.at(c.length()).x, 3, 1e-9);
    EXPECT_NEAR(c.at(c.length()).z, 4, 1e-9);
    EXPECT_NEAR(c.heading_at(0), std::atan2(3.0, 4.0), 0.05);
    EXPECT_NEAR(std::remainder(c.heading_at(c.length()) - M_PI / 2, 2 * M_PI), 0.0, 0.05);
    EXPECT_THROW((void)arrival_points({0, 0}, {0.01, 0}, std::nullopt), Error);
}

}  // namespace
}  // namespace phasefusion::rig
