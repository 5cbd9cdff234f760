#pragma once

#include <utility>
#include <vector>

#include "motion/joint_positions.h"

namespace phasefusion::eval {

// Smoothness and transition metrics on generated motion, used to judge joins between segments,
// loop seams and frame-rate changes. Torch-free and pure: no state, safe from any thread.
//
// All inputs are global joint positions motion::JointPositions [T, J, 3] in metres, Y up (as
// HumanML3D's recovered joints, floor at y = 0). Joint 0 is the root (pelvis). Frame counts are in
// frames of the motion's own rate; only root_speed takes the fps. Bad arguments (too few frames, a
// join or frame out of range, window < 1, mismatched shapes) throw Error{BadInput} naming the
// argument in where().field.

// FlowMDM's jerk, as FlowMDM's code computes it (data_loaders/humanml/utils/metrics.py,
// calculate_jerk): plain finite differences with no fps factor, vel = x[t+1]-x[t],
// acc = vel[t+1]-vel[t], jerk = acc[t+1]-acc[t] (so T-3 jerk frames; jerk frame i uses x[i..i+3]);
// per frame the L1 norm over xyz of each joint, then the max over joints. Needs T >= 4. -> [T-3]
std::vector<double> max_joint_jerk(const motion::JointPositions& joints);

// The max_joint_jerk curve over jerk frames [first, first + n), with NaN for frames outside the valid
// range [0, T-3). Any `first` is allowed; n >= 1, T >= 4. -> [n]
// FlowMDM's own transition curve for a transition length L (it crops motion frames
// [join - L/2, join - L/2 + L) and takes their jerk) is jerk_curve(joints, join - L/2, L - 3).
std::vector<double> jerk_curve(const motion::JointPositions& joints, int first, int n);

// The jerk curve in a window of `window` jerk frames around a join at frame `join` (the first frame
// of the new segment, 1 <= join <= T-1): jerk frames [join - window/2, join - window/2 + window),
// clipped to the valid range (frames outside are NaN in the returned curve of length `window`).
// Note the jerk frames that see the step x[join] - x[join-1] are join-3, join-2 and join-1 (jerk
// frame i spans x[i..i+3]), so they sit at curve indices window/2 - 3 .. window/2 - 1. -> [window]
std::vector<double> jerk_window(const motion::JointPositions& joints, int join, int window);

struct JerkSummary {
    std::vector<double> mean_curve;  // [window] mean over joins of the jerk_window curves (NaN-skipping)
    double peak_jerk       = 0;      // PJ: max of mean_curve
    double area_under_jerk = 0;      // AUJ: sum over window frames of |mean_curve - gt_level|
};

// FlowMDM's Peak Jerk and Area Under Jerk (utils/metrics.py, evaluate_jerk) over several joins, each
// a (motion, join frame) pair. A frame of mean_curve averages the joins whose curve is finite there
// and is NaN where none is; PJ and AUJ skip NaN frames (both NaN when every frame is). gt_level is
// the mean jerk of real data on the same scale: FlowMDM uses 0.033031363 for HumanML3D at 20 fps
// and 0.016383045 for BABEL at 30 fps. Needs at least one join; pointers must not be null.
JerkSummary summarize_jerk(const std::vector<std::pair<const motion::JointPositions*, int>>& joins,
                           int window, double gt_level);

// The same summary over curves already computed (e.g. jerk_curve for FlowMDM's exact crop). All
// curves must have the same length >= 1.
JerkSummary summarize_jerk_curves(const std::vector<std::vector<double>>& curves, double gt_level);

// The mean over joints of |x[join] - x[join-1]| (metres, Euclidean): the position step across a
// join, 1 <= join <= T-1.
double join_step(const motion::JointPositions& joints, int join);
// The median over frames t in [1, T) of the same step (the ordinary frame-to-frame motion), for
// comparison; an even count takes the mean of the two middle values. Needs T >= 2.
double median_frame_step(const motion::JointPositions& joints);

// Mean over joints of |a[ta, j] - b[tb, j]| in metres. a and b must have the same joint count.
double pose_distance(const motion::JointPositions& a, int ta, const motion::JointPositions& b, int tb);

// Loop seam: `cycle` has T+1 frames where frame T is the first frame of the next cycle. Returns the
// mean joint distance between frame T and frame 0 translated by the root's XZ drift (root = joint 0,
// drift = root[T] - root[0] in x and z only), so a loop that walks forward has no seam error while a
// change of height or pose across the seam counts. Needs T + 1 >= 2 frames.
double loop_seam_error(const motion::JointPositions& cycle);

// Root (joint 0) XZ path length divided by duration in seconds, (T-1)/fps: m/s. Needs T >= 2 and a
// finite fps > 0.
double root_speed(const motion::JointPositions& joints, double fps);

// Foot skating ratio as GMD and OmniControl evaluate it (calculate_skating_ratio): over the T-1 frame
// pairs (t, t+1), the fraction where some foot joint (SMPL / HumanML3D: 10 and 11) is below `height`
// metres in both frames, its XZ displacement over the pair exceeds `velocity` metres per frame, and
// the mean of that displacement over `avg_window` pairs centred on the pair (pairs
// [p - avg_window/2, p - avg_window/2 + avg_window), zero outside the clip, as scipy's
// uniform_filter1d with mode='constant') also exceeds it. Their thresholds are 0.05 m and 0.5 m/s at
// 20 fps = 0.025 m/frame with a 5-pair window; avg_window = 1 drops the window condition. Scale
// `velocity` by 20/fps for other rates. Needs T >= 2 and in-range, non-empty foot_joints.
double foot_skating_ratio(const motion::JointPositions& joints, const std::vector<int>& foot_joints,
                          double height = 0.05, double velocity = 0.025, int avg_window = 5);

}  // namespace phasefusion::eval
