#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "motion/feature_frames.h"
#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::data {

// Existing motion to continue from (generate --start-pose): a .bvh through the import rigs
// (`rig`: auto, a built-in name or a map file), resampled to `fps` as `import` does; or a .npy of
// HumanML3D features [T, D] / one frame [D], or of joint positions [T, J, 3] (metres, Y up, at
// `fps`). BadInput naming the file for anything else.
struct SourceMotion {
    motion::FeatureFrames features;  // [T, D] at fps
    // Global joints where the file has them (.bvh, joints .npy: [T + 1, J, 3]); for features, their
    // recovery (frame 0 at the origin facing +Z). Feature row t starts at joint frame t.
    motion::JointPositions joints;
};
SourceMotion read_motion_features(const std::filesystem::path& path, const motion::HmlSkeleton& skeleton,
                                  const std::string& rig = "auto", double fps = 20.0);

// Frame `frame` of it (-1: the last), BadInput ("--start-frame") when out of range.
std::vector<float> pick_frame(const motion::FeatureFrames& features, int frame, const std::string& source);

}  // namespace phasefusion::data
