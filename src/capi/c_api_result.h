#pragma once

#include <array>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/generation_output.h"
#include "model/text_to_motion.h"
#include "phasefusion.h"

// The handles are the C API's own types, declared in the global namespace by phasefusion.h.
struct pf_model {
    phasefusion::model::TextToMotion generator;
    std::string path;  // absolute, as the provenance records it
    std::string name, digest;
};

struct pf_result {
    phasefusion::model::GeneratedMotion motion;
    phasefusion::model::GenerateRequest request;
    nlohmann::json segments, provenance;
    phasefusion::model::MotionFormat default_format = phasefusion::model::MotionFormat::Json;

    // The arrays the accessors hand out, float32 copies of the motion's doubles.
    std::vector<float> joints, root;  // [T, J, 3], [T, 3]
    std::vector<std::string> segment_texts;
    std::vector<std::string> notices;  // what the CLI warns about (model::request_notices)

    // Made on first request (a rigid fit, a formatted file): a caller that reads only the joints
    // pays for neither. Guarded, since a result may be read from several threads.
    std::mutex lazy_mutex;
    std::optional<std::vector<float>> local_rotations, rest_offsets;  // [T, J, 4], [J, 3]
    std::vector<int32_t> parents;                                     // [J]
    std::array<std::optional<std::string>, 4> files;                  // by MotionFormat
    std::string side_file;                                            // the last one asked for
};

namespace phasefusion::capi {

// A result of `motion` generated for `request` on `model`: the segment and provenance records of
// the CLI and the server (their files' bytes for the same request), the borrowed arrays filled.
pf_result* make_result(const pf_model& model, model::GeneratedMotion motion, model::GenerateRequest request,
                       model::MotionFormat default_format);

// The rigid fit's local rotations and rest offsets, made once.
void ensure_rotations(pf_result& result);
const std::string& result_file(pf_result& result, model::MotionFormat format);
const std::string& result_side_file(pf_result& result, const std::string& output_name);

}  // namespace phasefusion::capi
