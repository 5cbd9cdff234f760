#include "motion/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"

namespace phasefusion::motion {
namespace {

// x = frame index, y = 2 * frame index, z = joint: linear in time, so interpolation is exact.
JointPositions ramp(int n_frames, int n_joints) {
    JointPositions p(n_frames, n_joints);
    for (int t = 0; t < n_frames; ++t)
        for (int j = 0; j < n_joints; ++j) p.set(t, j, {double(t), 2.0 * t, double(j)});
    return p;
}

TEST(Resample, FrameCounts) {
    EXPECT_EQ(resampled_frame_count(265, 30, 20), 177);
    EXPECT_EQ(resampled_frame_count(241, 60, 20), 81);
    EXPECT_EQ(resampled_frame_count(3, 10, 30), 7);
    EXPECT_EQ(resampled_frame_count(1, 30, 20), 1);
    EXPECT_EQ(resampled_frame_count(0, 30, 20), 0);
}

TEST(Resample, DownsamplesByInterpolation) {
    JointPositions out = resample_linear(ramp(265, 2), 30, 20);
    ASSERT_EQ(out.n_frames, 177);
    ASSERT_EQ(out.n_joints, 2);
    for (int k = 0; k < out.n_frames; ++k) {
        EXPECT_NEAR(out.at(k, 1).x, 1.5 * k, 1e-9);
        EXPECT_NEAR(out.at(k, 1).y, 3.0 * k, 1e-9);
        EXPECT_DOUBLE_EQ(out.at(k, 1).z, 1.0);
    }
}

TEST(Resample, IntegerRatioCopiesFrames) {
    JointPositions in = ramp(11, 1);
    in.set(4, 0, {100, -7, 3});  // not on the ramp: must be copied exactly, not blended
    JointPositions out = resample_linear(in, 60, 30);
    ASSERT_EQ(out.n_frames, 6);
    EXPECT_EQ(out.at(2, 0).x, 100);
    EXPECT_EQ(out.at(2, 0).y, -7);
    EXPECT_EQ(out.at(5, 0).x, 10);
}

TEST(Resample, UpsamplesAndKeepsTheLastFrame) {
    JointPositions out = resample_linear(ramp(3, 1), 10, 30);
    ASSERT_EQ(out.n_frames, 7);
    EXPECT_NEAR(out.at(1, 0).x, 1.0 / 3, 1e-12);
    EXPECT_NEAR(out.at(6, 0).x, 2.0, 1e-12);
}

TEST(Resample, SameRateIsIdentity) {
    JointPositions in  = ramp(9, 3);
    JointPositions out = resample_linear(in, 20, 20);
    EXPECT_EQ(out.xyz, in.xyz);
}

TEST(Resample, RejectsBadRates) {
    for (double fps : {0.0, -5.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
        try {
            resample_linear(ramp(3, 1), 30, fps);
            FAIL() << "expected BadInput for " << fps;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput);
            EXPECT_EQ(e.where().field, "fps");
            EXPECT_NE(e.message().find("positive"), std::string::npos);
        }
    }
}

}  // namespace
}  // namespace phasefusion::motion
