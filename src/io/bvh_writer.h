#pragma once

#include <filesystem>
#include <string>

#include "io/bvh_reader.h"

namespace phasefusion::io {

struct BVHWriteOptions {
    int decimals = 6;  // fixed-point digits for OFFSETs and channel values (6: 1e-6 of the file unit)
};

// BVH text of `bvh`: tab-indented HIERARCHY, "Frames:", "Frame Time:" and one line per frame,
// '\n' line ends. Values are written as they are, unless reading the text back with
// PositionChannelMode::Auto would resolve a different mode than bvh.position_mode; then the
// channels are rewritten into the other reading (with_position_mode) so that read_bvh(write(x))
// always has x's global positions. Throws Internal when the struct is inconsistent (validate_bvh).
std::string format_bvh(const BVHFile& bvh, const BVHWriteOptions& options = {});

// format_bvh written atomically (a temporary file beside `path`, renamed over it): readers see the
// old file or the whole new one, never a partial BVH.
void write_bvh(const std::filesystem::path& path, const BVHFile& bvh, const BVHWriteOptions& options = {});

}  // namespace phasefusion::io
