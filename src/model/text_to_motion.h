#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "compose/time_grid.h"
#include "model/model_file.h"
#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::phase {
class PhaseCodec;
}

namespace phasefusion::model {

// One prompt to one motion (paper 3.4): text features -> DDIM/DDPM with classifier-free guidance
// -> phase parameters X -> the time grid of the predicted timing (compose/time_grid.h) -> the
// signal and the PAE decoder -> 263-d features -> joints. One diffusion call for any length.
struct GenerateRequest {
    std::string text;
    int n_frames    = 196;
    uint64_t seed   = 0;
    bool ddpm       = false;  // else DDIM
    int steps       = 50;     // DDIM steps
    double eta      = 0;
    double guidance = 2.5;
    double period   = 0;  // frames; > 0 overrides the predicted period (the ramps stay predicted)
    int threads     = 0;  // 0: all cores
    std::function<void(int done, int total)> on_step;
};

struct GeneratedMotion {
    motion::FeatureFrames features;   // [T, D] raw
    motion::JointPositions joints;    // [T, 22, 3] metres, Y up
    compose::SegmentTiming predicted;  // what the timing head said for the text
    compose::TimeGrid grid;            // what was used
    int n_denoiser_calls = 0;
};

class TextToMotion {
  public:
    // A packed model file (model_file.h) or a MODEL_DIR with pae.pfb and diffusion.pfb.
    static TextToMotion load(const std::filesystem::path& model);
    TextToMotion(TextToMotion&&) noexcept;
    TextToMotion& operator=(TextToMotion&&) noexcept;
    ~TextToMotion();

    GeneratedMotion generate(const GenerateRequest& request) const;
    compose::SegmentTiming predict_timing(const std::string& text) const;
    // Words of the text the model's vocabulary does not have (they read as <unk>).
    std::vector<std::string> unknown_words(const std::string& text) const;

    const ModelInfo& info() const;  // for a MODEL_DIR: name = the folder, digest of diffusion.pfb
    int feature_dim() const;
    // The text encoder's feature of a caption [C] (nearest-caption checks).
    std::vector<float> text_feature(const std::string& text) const;
    const phase::PhaseCodec& codec() const;  // the PAE (decoder only for a packed file)

  private:
    struct Impl;
    explicit TextToMotion(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace phasefusion::model
