#pragma once

// Joints whose metrics can be worked out by hand, for the evaluation commands' real rows. Every
// coordinate is a multiple of 1/1024 m, so the float32 .npy files hold them exactly and every
// difference the metrics take is exact.
//
// A step clip of T frames (22 joints, Y up, 20 fps), m = T / 2:
//   joint j at frame t = b_j + t * v * x + (t >= m ? s_j : 0) * (y + z)
//   b_j = (j / 8, 0.5 + j / 64, j / 16), the feet (10, 11) at height 1/32 instead;
//   v = 1/16 m per frame (1.25 m/s), s_j = (j + 1) / 256 m.
// So every frame step is v except the one into frame m, sqrt(v^2 + 2 s_j^2) per joint; the
// third differences are zero except at jerk frames m-3, m-2, m-1 where the step gives s_j (1, -2, 1)
// in y and z (L1 over xyz: 2 s_j, 4 s_j, 2 s_j; the max over joints is joint 21's); the feet are on
// the floor (below 5 cm) and slide at v > 0.025 m per frame until the step lifts them to 7.4 cm.
#include <filesystem>
#include <vector>

#include "motion/joint_positions.h"

namespace phasefusion::test {

constexpr double kStepV    = 1.0 / 16;
constexpr double kStepSMax = 22.0 / 256;
inline double step_s(int j) {
    return (j + 1) / 256.0;
}

motion::JointPositions step_clip(int n_frames);

// A rigid pose turning about the vertical axis through the pelvis by `theta` radians a frame
// (x' = x cos + z sin, z' = -x sin + z cos, which adds theta to the facing angle) while the pelvis
// walks v = 1/16 m per frame along x: heading theta * 180 / pi * 200 degrees per 10 s, speed 1.25
// m/s at 20 fps.
motion::JointPositions turning_clip(int n_frames, double theta);

// What the join metrics of eval/join_metrics.h must give for real joins at the middle frame of
// step clips of these lengths (all >= window + 4), worked out from the construction above.
struct StepJoinExpect {
    double join_step_mm = 0, step_over_median = 0, peak_jerk = 0, area_under_jerk = 0, jerk_level = 0;
    std::vector<double> mean_jerk_curve;  // [window - 3]
    double median_step_mm = 0;
    // GMD's foot skating over the whole clip and over the window frames [m - W/2, m + W/2).
    double skating_whole = 0, skating_window = 0;
};
StepJoinExpect step_join_expect(const std::vector<int>& n_frames, int window);

}  // namespace phasefusion::test
