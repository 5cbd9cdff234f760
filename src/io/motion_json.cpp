#include "io/motion_json.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace phasefusion::io {

std::string format_motion_json(const motion::JointPositions& joints, const motion::HmlSkeleton& sk,
                               double fps, const std::string& segments_json,
                               const std::string& provenance_json, const std::vector<uint8_t>* contacts) {
    PF_CHECK(joints.n_joints == sk.n_joints(), "joints do not match the skeleton");
    PF_CHECK(!contacts || contacts->size() == static_cast<size_t>(joints.n_frames) * 4,
             "{} contact values for {} frames", contacts ? contacts->size() : 0, joints.n_frames);
    const nlohmann::json segments = nlohmann::json::parse(segments_json);
    const nlohmann::json prov     = nlohmann::json::parse(provenance_json);
    PF_CHECK(segments.is_array() && prov.is_object(), "segments must be an array, provenance an object");
    nlohmann::json skeleton = {{"name", sk.name}, {"joints", sk.joint_names}, {"parents", sk.parents}};
    // The joints array is written by hand: nlohmann would print doubles with 17 digits.
    std::string out =
        fmt::format("{{\"format\": \"phasefusion-motion\", \"format_version\": {}", contacts ? 2 : 1);
    out +=
        fmt::format(", \"fps\": {}, \"n_frames\": {}, \"units\": \"m\", \"up\": \"y\"", fps, joints.n_frames);
    out += ",\n \"skeleton\": " + skeleton.dump();
    out += ",\n \"segments\": " + segments.dump();
    out += ",\n \"provenance\": " + prov.dump();
    if (contacts) {
        out += ",\n \"contacts\": [";
        for (int t = 0; t < joints.n_frames; ++t) {
            const uint8_t* c = &(*contacts)[static_cast<size_t>(t) * 4];
            out += fmt::format("{}[{},{},{},{}]", t ? "," : "", c[0] ? 1 : 0, c[1] ? 1 : 0, c[2] ? 1 : 0,
                               c[3] ? 1 : 0);
        }
        out += "]";
    }
    out += ",\n \"joints\": [";
    std::string num;
    for (int t = 0; t < joints.n_frames; ++t) {
        out += t ? ",\n  [" : "\n  [";
        for (int j = 0; j < joints.n_joints; ++j) {
            const double* p = &joints.xyz[(static_cast<size_t>(t) * joints.n_joints + j) * 3];
            out += fmt::format("{}[{:.6f},{:.6f},{:.6f}]", j ? "," : "", p[0], p[1], p[2]);
        }
        out += "]";
    }
    out += "]}\n";
    return out;
}

void write_motion_json(const std::filesystem::path& path, const motion::JointPositions& joints,
                       const motion::HmlSkeleton& skeleton, double fps, const std::string& segments_json,
                       const std::string& provenance_json) {
    write_file_atomic(path, format_motion_json(joints, skeleton, fps, segments_json, provenance_json));
}

}  // namespace phasefusion::io
