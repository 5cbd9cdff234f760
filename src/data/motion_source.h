#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "motion/feature_frames.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::data {

// Existing motion to continue from (generate --start-pose): a .bvh through the import rigs
// (`rig`: auto, a built-in name or a map file), resampled to `fps` as `import` does; or a .npy of
// HumanML3D features [T, D] / one frame [D], or of joint positions [T, J, 3] (metres, Y up, at
// `fps`). Returns the features [T, D] at `fps`; BadInput naming the file for anything else.
motion::FeatureFrames read_motion_features(const std::filesystem::path& path,
                                           const motion::HmlSkeleton& skeleton,
                                           const std::string& rig = "auto", double fps = 20.0);

// Frame `frame` of it (-1: the last), BadInput ("--start-frame") when out of range.
std::vector<float> pick_frame(const motion::FeatureFrames& features, int frame, const std::string& source);

}  // namespace phasefusion::data
