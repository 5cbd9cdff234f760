#pragma once

#include <filesystem>
#include <vector>

#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::io {

// npy <-> motion arrays, with the shape and finiteness checks every front end needs. Errors name
// the file and say which shape was expected.
motion::JointPositions read_joints_npy(const std::filesystem::path& path, int n_joints);
motion::FeatureFrames read_features_npy(const std::filesystem::path& path, int dim);
std::vector<motion::Vec3> read_offsets_npy(const std::filesystem::path& path, int n_joints);

void write_joints_npy(const std::filesystem::path& path, const motion::JointPositions& joints);
void write_features_npy(const std::filesystem::path& path, const motion::FeatureFrames& features);

}  // namespace phasefusion::io
