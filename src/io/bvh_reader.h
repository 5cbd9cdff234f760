#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "motion/joint_positions.h"
#include "motion/quaternion.h"
#include "motion/skeleton_hierarchy.h"

namespace phasefusion::io {

// BVH motion capture text (Biovision hierarchy): a HIERARCHY of joints with rest OFFSETs and
// CHANNELS, then MOTION with one line of channel values per frame. Positions are in the file's own
// units (cm for the Bandai and CMU CC_Base rigs) and axes; rotations in degrees, applied in
// channel order as intrinsic rotations (CHANNELS ... Zrotation Xrotation Yrotation means
// R = Rz * Rx * Ry for column vectors), see motion/euler.h.

enum class BVHChannel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

std::string_view to_string(BVHChannel channel);
// Case-insensitive ("Xposition", "XPOSITION"); nullopt for anything else.
std::optional<BVHChannel> parse_bvh_channel(std::string_view name);
inline bool is_position(BVHChannel c) {
    return c <= BVHChannel::Zposition;
}
inline int channel_axis(BVHChannel c) {
    return static_cast<int>(c) % 3;
}  // 0 = X, 1 = Y, 2 = Z

// What a joint's position channels mean. Exporters disagree:
//   AddToOffset:   local translation = OFFSET + channels (the common reading; CMU CC_Base root).
//   ReplaceOffset: each position channel replaces that OFFSET component (Bandai Namco: every joint
//                  carries position channels equal to its OFFSET, and the Hips OFFSET is stale).
//   Auto:          decided per file by infer_position_mode() below.
enum class PositionChannelMode { AddToOffset, ReplaceOffset, Auto };
std::string_view to_string(PositionChannelMode mode);

struct BVHJoint {
    std::string name;  // End Sites: "<parent name>_End"
    int parent = -1;
    motion::Vec3 offset;               // rest position in the parent's frame, file units
    std::vector<BVHChannel> channels;  // in file order; always empty for End Sites
    int first_channel = 0;             // column of channels[0] in a motion row
    bool end_site     = false;
    long line         = 0;  // 1-based line of the ROOT / JOINT / End Site keyword
};

// Resource bounds, checked before anything of that size is allocated. Change them per call.
struct BVHLimits {
    long max_joints = 10000;                // ROOT + JOINT + End Site blocks
    int max_depth   = 256;                  // nesting levels below ROOT: the parser recurses per level,
                                            // and under ASan 1000 levels overflowed an 8 MB stack
    long long max_values     = 10'000'000;  // n_frames * n_channels
    long long max_file_bytes = 1LL << 30;   // read_bvh refuses larger files before reading them
};

struct BVHReadOptions {
    PositionChannelMode position_mode = PositionChannelMode::Auto;
    BVHLimits limits;
};

struct BVHFile {
    std::string source;            // the path or name errors refer to
    std::vector<BVHJoint> joints;  // file (pre-)order: parents before children, End Sites included
    int n_channels    = 0;
    int n_frames      = 0;
    double frame_time = 0;       // seconds per frame, > 0
    std::vector<double> values;  // [n_frames, n_channels], row = one MOTION line
    // Never Auto once read: what Auto resolved to, or what the caller forced.
    PositionChannelMode position_mode = PositionChannelMode::AddToOffset;

    double value(int frame, int channel) const {
        return values[static_cast<size_t>(frame) * n_channels + channel];
    }
    // 1 / frame_time, snapped to the nearest integer when within 0.01 % of it (Frame Time 0.0333333
    // is 30 fps, 0.016667 is 60 fps), so frame counts after resampling come out as intended.
    double fps() const;
    // Index of the joint (never an End Site) called `name`; -1 if none.
    int find_joint(std::string_view name) const;
    // Joints excluding End Sites.
    int n_real_joints() const;
};

// Parse errors are BadInput with Where{source, line} of the offending line. read_bvh also throws Io
// when the file cannot be read.
BVHFile read_bvh(const std::filesystem::path& path, const BVHReadOptions& options = {});
BVHFile parse_bvh(std::string_view text, const std::string& source, const BVHReadOptions& options = {});

// The Auto rule, on frame data already read:
//  1. Non-root joints that have position channels and a non-zero OFFSET vote: a joint whose
//     frame-0 channel values equal its OFFSET (within 1e-3 * max(1, |OFFSET|)) votes Replace. If at
//     least half vote Replace the file is ReplaceOffset, else AddToOffset. (Bandai: 20 of 21.)
//  2. Otherwise, when the root has a non-zero OFFSET and a position channel on the OFFSET's largest
//     axis, the file is ReplaceOffset if that channel's median over frames lies within 25 % of the
//     OFFSET component (the channels are absolute), else AddToOffset (they are displacements; CMU
//     CC_Base variant A: OFFSET y 105.2, channel median near 0).
//  3. Otherwise AddToOffset; with a zero root OFFSET both readings agree anyway.
PositionChannelMode infer_position_mode(const BVHFile& bvh);

// The same motion expressed in the other reading (channel values shifted by the OFFSETs), so that
// global positions are unchanged. `target` must not be Auto.
BVHFile with_position_mode(const BVHFile& bvh, PositionChannelMode target);

// Throws Internal unless the struct is consistent (parents, channel columns, value count, frame
// time); for structs built in code before writing.
void validate_bvh(const BVHFile& bvh);

// The joint tree; with include_end_sites = false, End Sites (always leaves) are dropped.
motion::SkeletonHierarchy bvh_skeleton(const BVHFile& bvh, bool include_end_sites = false);
// Per-frame local translations and rotations following bvh.position_mode.
motion::LocalMotion bvh_local_motion(const BVHFile& bvh, bool include_end_sites = false);
// Global joint positions [n_frames, n_joints, 3] in file units and axes, joints in bvh_skeleton's
// order.
motion::JointPositions bvh_positions(const BVHFile& bvh, bool include_end_sites = false);

}  // namespace phasefusion::io
