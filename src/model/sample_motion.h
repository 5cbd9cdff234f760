#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "motion/feature_frames.h"

namespace phasefusion::model {

// The torch-free face of generation for front ends (the CLI links torch but its files need not
// include it): one caption -> raw features, through MotionGenerator.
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

SampleMotionResult sample_motion(const std::filesystem::path& model_dir, const SampleMotionRequest& request);

// The model's pose size (for reading --start-pose before sampling).
int model_pose_dim(const std::filesystem::path& model_dir);

}  // namespace phasefusion::model
