#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::io {

// The `.json` output of `generate`, the format the web viewer reads (docs/formats.md):
//   {"format": "phasefusion-motion", "format_version": 2, "fps", "n_frames", "units": "m", "up": "y",
//    "skeleton": {"name", "joints": [names], "parents": [ints]},
//    "segments": [...], "provenance": {...}, "contacts": [[la, lt, ra, rt] x T],
//    "joints": [[[x, y, z] x J] x T]}
// "contacts" (version 2) are the clean-up's foot contacts, 0 or 1 per frame in the order of the
// features' contact channels (left ankle, left toe, right ankle, right toe). Without contacts (no
// clean-up) the file is version 1, byte for byte what earlier builds wrote.
// `segments_json` and `provenance_json` are JSON documents (an array and an object) the caller built.
// Positions are written with 6 decimals (micrometres).
std::string format_motion_json(const motion::JointPositions& joints, const motion::HmlSkeleton& skeleton,
                               double fps, const std::string& segments_json,
                               const std::string& provenance_json,
                               const std::vector<uint8_t>* contacts = nullptr);  // [T, 4] or none

// Atomic.
void write_motion_json(const std::filesystem::path& path, const motion::JointPositions& joints,
                       const motion::HmlSkeleton& skeleton, double fps, const std::string& segments_json,
                       const std::string& provenance_json);

}  // namespace phasefusion::io
