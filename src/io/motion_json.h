#pragma once

#include <filesystem>
#include <string>

#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::io {

// The `.json` output of `generate`, the format the web viewer reads (docs/formats.md):
//   {"format": "phasefusion-motion", "format_version": 1, "fps", "n_frames", "units": "m", "up": "y",
//    "skeleton": {"name", "joints": [names], "parents": [ints]},
//    "joints": [[[x, y, z] x J] x T], "segments": [...], "provenance": {...}}
// `segments_json` and `provenance_json` are JSON documents (an array and an object) the caller built.
// Positions are written with 6 decimals (micrometres).
std::string format_motion_json(const motion::JointPositions& joints, const motion::HmlSkeleton& skeleton,
                               double fps, const std::string& segments_json,
                               const std::string& provenance_json);

// Atomic.
void write_motion_json(const std::filesystem::path& path, const motion::JointPositions& joints,
                       const motion::HmlSkeleton& skeleton, double fps, const std::string& segments_json,
                       const std::string& provenance_json);

}  // namespace phasefusion::io
