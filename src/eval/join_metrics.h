#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "motion/joint_positions.h"

namespace phasefusion::eval {

// The measurements of a set of joins that `eval-compose` and `evaluate` report, on global joints
// (metres, 20 fps): FlowMDM's jerk crop around each join (motion frames [join - W/2, join + W/2),
// i.e. jerk_curve(joints, join - W/2, W - 3)), the position step across the join and that step
// over the motion's median frame step.
struct JoinSet {
    int window = 30;
    std::vector<std::vector<double>> jerk_curves;
    std::vector<double> step_mm, step_ratio;

    explicit JoinSet(int window_frames = 30) : window(window_frames) {}
    // A join at frame `join` (the first frame after it) of `joints`.
    void add(const motion::JointPositions& joints, int join);
    int size() const { return static_cast<int>(jerk_curves.size()); }
};

// {joins, join_step_mm, join_step_over_median_step, peak_jerk, area_under_jerk, mean_jerk_curve}
// with FlowMDM's PJ and AUJ against the real jerk level `gt_level`. BadInput for an empty set.
nlohmann::json summarize_joins(const JoinSet& joins, double gt_level);

// Real joins for the reference row: the middle frame of every clip of at least window + 4 frames
// (the frames before and after it are two consecutive windows of one take), and the real jerk
// level (AUJ's reference): the mean max-joint jerk over every frame of those clips.
struct RealJoins {
    JoinSet joins;
    double jerk_level = 0;
};
RealJoins real_joins(const std::vector<motion::JointPositions>& clips, int window);

double mean_of(const std::vector<double>& values);  // 0 for none

}  // namespace phasefusion::eval
