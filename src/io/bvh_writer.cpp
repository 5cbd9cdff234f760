#include "io/bvh_writer.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/float_chars.h"

namespace phasefusion::io {
namespace {

// Values that would print as "-0.000000" print as "0.000000".
double clean(double v, double half_ulp) {
    return std::abs(v) < half_ulp ? 0.0 : v;
}

// The BVH that read_bvh(Auto) will read with bvh.position_mode.
const BVHFile& unambiguous(const BVHFile& bvh, BVHFile& storage) {
    if (infer_position_mode(bvh) == bvh.position_mode) return bvh;
    PositionChannelMode other = bvh.position_mode == PositionChannelMode::AddToOffset
                                    ? PositionChannelMode::ReplaceOffset
                                    : PositionChannelMode::AddToOffset;
    storage                   = with_position_mode(bvh, other);
    PF_CHECK(infer_position_mode(storage) == storage.position_mode,
             "neither reading of the position channels survives a round trip; set the root OFFSET to 0");
    return storage;
}

}  // namespace

std::string format_bvh(const BVHFile& input, const BVHWriteOptions& options) {
    validate_bvh(input);
    PF_CHECK(options.decimals >= 1 && options.decimals <= 17, "decimals {} must be in [1, 17]",
             options.decimals);
    BVHFile storage;
    const BVHFile& bvh = unambiguous(input, storage);
    const int d        = options.decimals;
    const double half  = 0.5 * std::pow(10.0, -d);

    fmt::memory_buffer out;
    auto indent = [&](int depth) {
        for (int i = 0; i < depth; ++i) out.push_back('\t');
    };
    auto write_offset = [&](const motion::Vec3& o, int depth) {
        indent(depth);
        fmt::format_to(std::back_inserter(out), "OFFSET {:.{}f} {:.{}f} {:.{}f}\n", clean(o.x, half), d,
                       clean(o.y, half), d, clean(o.z, half), d);
    };

    fmt::format_to(std::back_inserter(out), "HIERARCHY\n");
    // Depth of each joint; a joint's block closes before the next joint whose depth is not greater.
    std::vector<int> depth(bvh.joints.size());
    for (size_t j = 0; j < bvh.joints.size(); ++j) {
        const BVHJoint& joint = bvh.joints[j];
        depth[j]              = joint.parent < 0 ? 0 : depth[joint.parent] + 1;
        if (j > 0) {
            for (int k = depth[j - 1]; k >= depth[j]; --k) {
                indent(k);
                out.push_back('}');
                out.push_back('\n');
            }
        }
        indent(depth[j]);
        if (joint.end_site)
            fmt::format_to(std::back_inserter(out), "End Site\n");
        else
            fmt::format_to(std::back_inserter(out), "{} {}\n", joint.parent < 0 ? "ROOT" : "JOINT",
                           joint.name);
        indent(depth[j]);
        fmt::format_to(std::back_inserter(out), "{{\n");
        write_offset(joint.offset, depth[j] + 1);
        if (!joint.end_site) {
            indent(depth[j] + 1);
            fmt::format_to(std::back_inserter(out), "CHANNELS {}", joint.channels.size());
            for (BVHChannel c : joint.channels) fmt::format_to(std::back_inserter(out), " {}", to_string(c));
            out.push_back('\n');
        }
    }
    for (int k = depth.back(); k >= 0; --k) {
        indent(k);
        out.push_back('}');
        out.push_back('\n');
    }

    fmt::format_to(std::back_inserter(out), "MOTION\nFrames: {}\nFrame Time: {:.9g}\n", bvh.n_frames,
                   bvh.frame_time);
    // to_chars (core/float_chars.h), not fmt::format_to: the same correctly rounded digits ("%.*f"),
    // without parsing a format string per value (the motion block is nearly all of a file: 2 us a
    // frame, not 12).
    out.reserve(out.size() + static_cast<size_t>(bvh.n_frames) * bvh.n_channels * (d + 6));
    char number[400];  // the largest double in fixed notation with 17 decimals fits
    for (int f = 0; f < bvh.n_frames; ++f) {
        for (int c = 0; c < bvh.n_channels; ++c) {
            if (c > 0) out.push_back(' ');
            const auto r = fixed_to_chars(number, number + sizeof number, clean(bvh.value(f, c), half), d);
            PF_CHECK(r.ec == std::errc(), "BVH value {} does not fit {} decimals", bvh.value(f, c), d);
            out.append(number, r.ptr);
        }
        out.push_back('\n');
    }
    return fmt::to_string(out);
}

void write_bvh(const std::filesystem::path& path, const BVHFile& bvh, const BVHWriteOptions& options) {
    std::string text = format_bvh(bvh, options);
    write_file_atomic(path, text);
}

}  // namespace phasefusion::io
