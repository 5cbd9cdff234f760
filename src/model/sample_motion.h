#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "motion/feature_frames.h"

namespace phasefusion::model {

// `phasefusion sample`: one caption -> raw features over n_frames at one period, from a model folder
// (pae.pfb + diffusion.pfb) or a packed model file, without the composition of text_to_motion.h.
struct SampleMotionRequest {
    std::string text;
    std::vector<float> start_pose;  // raw [D], or empty: no pose
    int n_frames         = 120;
    double period_frames = 0;      // 0: the model's default
    bool ddpm            = false;  // else DDIM
    int steps            = 50;     // DDIM steps
    double eta           = 0;
    double guidance      = 2.5;
    uint64_t seed        = 0;
    int threads          = 0;  // 0: runtime default
    // A CLIP model: another copy of the archive / vocabulary it was trained with (default: the
    // paths recorded in the bundle).
    std::filesystem::path clip_archive, clip_vocab;
    std::function<void(int done, int total)> on_step;
};

struct SampleMotionResult {
    motion::FeatureFrames features;  // [n_frames, D] raw
    double period_frames = 0;        // the period used
    int n_calls          = 0;        // denoising steps run
};

// On the torch-free runtime (src/infer; pf_generate). Models with the built-in text encoder only.
SampleMotionResult sample_motion(const std::filesystem::path& model_dir, const SampleMotionRequest& request);
// On libtorch (MotionGenerator; pf_model): every model, CLIP ones too (clip_archive, clip_vocab).
// The same request and seed give the same motion as sample_motion, to float tolerance.
SampleMotionResult sample_motion_torch(const std::filesystem::path& model_dir,
                                       const SampleMotionRequest& request);

// From the diffusion model's JSON alone (no weights, no CLIP archive): its pose size (for reading
// --start-pose before sampling) and its text encoder ("builtin" or "clip").
int model_pose_dim(const std::filesystem::path& model_dir);
std::string model_text_encoder(const std::filesystem::path& model_dir);

}  // namespace phasefusion::model
