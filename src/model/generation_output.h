#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/text_to_motion.h"

namespace phasefusion::model {

// The output files of `generate`, as bytes: what the CLI writes and the server answers, built in
// one place so that the same request gives the same bytes from both.
enum class MotionFormat { Bvh, Npy, Json, Glb };

// What the provenance records beyond the request itself.
struct ProvenanceSources {
    std::string start_pose;            // the --start-pose file as given ("" for none)
    int start_frame = -1;              // --start-frame as given
    std::string timeline;              // the --timeline file as given ("" for none)
    std::filesystem::path model_file;  // written absolute and normalised
    std::string program_version;
};

// The per-segment records (text, frames, timing, join, mix) and the provenance object
// ({"request", "model", "program", "timing"}) of a generated motion; `q` is the request that made it.
nlohmann::json generated_segments_json(const GeneratedMotion& m, const GenerateRequest& q);
nlohmann::json generated_provenance_json(const GeneratedMotion& m, const GenerateRequest& q,
                                         const ModelInfo& info, const ProvenanceSources& sources);

// OUT's bytes: JSON joints (the viewer's format, io/motion_json.h), BVH (SMPL-22, centimetres),
// npy features [T, D] or glTF binary (io/gltf_writer.h: the BVH's skeleton and rotations, metres,
// the provenance in asset.extras).
std::string format_generated_motion(MotionFormat format, const GeneratedMotion& m,
                                    const nlohmann::json& segments, const nlohmann::json& provenance);
// What `generate` warns about before it runs `q` on `gen` (`model_file` as the user named it), one
// message each: the words of a prompt or mix the model does not know. The CLI prints them on stderr;
// the C API hands them to its caller.
std::vector<std::string> request_notices(const TextToMotion& gen, const GenerateRequest& q,
                                         const std::string& model_file);

// The OUT.json written beside a BVH or npy output: the provenance, the segments and OUT's name.
std::string format_side_json(const nlohmann::json& segments, const nlohmann::json& provenance,
                             const std::string& output_name);

}  // namespace phasefusion::model
