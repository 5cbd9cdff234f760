#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io/bundle_file.h"
#include "phase/pae_batch.h"
#include "phase/pae_config.h"

namespace phasefusion::phase {

// pae.pfb: a bundle with {"kind": "pae", "config": ..., "training": ...}, the motion Mean/Std the
// model was trained with (stats.motion_mean/std [D]) and every parameter and buffer under "pae.".
struct PAEModelFile {
    PAEConfig config;
    std::vector<float> mean, std;  // [D]
    std::shared_ptr<MotionAutoencoderImpl> model;
    std::string training_json;  // what the trainer stored (step, seconds, log), "{}" if nothing
};

// A model directory (reads its pae.pfb) or a bundle file. Errors name the file and the entry.
PAEModelFile load_pae_model(const std::filesystem::path& model);
// From a bundle that holds a PAE under `prefix` ("pae." in pae.pfb; the packed model file of
// model/ too) with `config_json` its config and stats under prefix + "stats.motion_*" (pae.pfb:
// "stats.motion_*", stats_prefix ""). decoder_only: the encoder's entries may be absent (generation
// never reads them; they keep their initial values).
PAEModelFile load_pae_model_from(const io::BundleReader& r, const std::string& config_json,
                                 const std::string& prefix, const std::string& stats_prefix,
                                 bool decoder_only);
// Whether a parameter or buffer name (without prefix) is read by decode(): the decoder and the
// frequency table.
bool is_pae_decoder_entry(const std::string& name);

// `extra_tensors` go in beside the weights (the trainer's optimiser state).
void write_pae_model(const std::filesystem::path& path, MotionAutoencoderImpl& model, const PAEConfig& config,
                     const std::vector<float>& mean, const std::vector<float>& std,
                     const std::string& training_json,
                     const std::vector<std::pair<std::string, torch::Tensor>>& extra_tensors = {});

// Tensors in and out of bundles, float32.
void add_tensor(io::BundleWriter& w, const std::string& name, const torch::Tensor& t);
// Copies the entry into dst, which fixes the expected shape (a mismatch names the entry).
void load_tensor(const io::BundleReader& r, const std::string& name, torch::Tensor& dst);

constexpr const char* kPAEModelFile = "pae.pfb";

}  // namespace phasefusion::phase
