#pragma once

#include <vector>

#include "motion/feature_frames.h"
#include "motion/hml_layout.h"

namespace phasefusion::data {

// Mean and Std of feature frames as HumanML3D's cal_mean_variance computes them: per-column mean
// and population std over all frames, then each named group's std replaced by the group's average
// std (root rotation velocity, root linear velocity, root y, ric, rot6d, local velocity, contacts).
// A group whose average std is 0 (e.g. contacts that never change) gets 1 so normalising is safe;
// `n_zero_groups` counts them.
struct FeatureStats {
    std::vector<float> mean, std;  // [D]
    int n_zero_groups = 0;
};

FeatureStats compute_feature_stats(const std::vector<const motion::FeatureFrames*>& clips,
                                   const motion::HmlLayout& layout);

}  // namespace phasefusion::data
