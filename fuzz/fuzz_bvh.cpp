// parse_bvh, then forward kinematics (bvh_positions) on whatever parses.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "io/bvh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        // Small bounds keep one input fast (FK is O(frames * joints)) and the recursion shallow.
        io::BVHReadOptions options;
        options.limits.max_joints = 256;
        options.limits.max_depth  = 64;
        options.limits.max_values = 20000;
        io::BVHFile bvh           = io::parse_bvh(fuzz::as_text(data, size), "fuzz.bvh", options);
        if (bvh.position_mode == io::PositionChannelMode::Auto) fuzz::fail("position_mode left Auto");
        if (bvh.values.size() != static_cast<size_t>(bvh.n_frames) * static_cast<size_t>(bvh.n_channels))
            fuzz::fail("values.size() != n_frames * n_channels");
        if (!(bvh.frame_time > 0) || !std::isfinite(bvh.frame_time)) fuzz::fail("frame_time not > 0");
        motion::JointPositions p = io::bvh_positions(bvh);
        motion::JointPositions e = io::bvh_positions(bvh, /*include_end_sites=*/true);
        (void)p;
        (void)e;
    });
}
