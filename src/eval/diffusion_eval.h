#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::eval {

// A quick text-motion agreement check for a trained model on a labelled dataset, without the
// community evaluator networks (those need HumanML3D's pretrained text-motion encoders). A clip's
// label is its first caption. For every label of the split we generate one motion from that
// caption and compare its root-relative joints (the features' ric slice, heading frame, metres)
// with every real clip of the split: the distance to a clip is the smallest mean per-joint error
// over alignments of a `window`-frame stretch of the generated motion against the clip (the phase
// of the generated loop is arbitrary, so the real clip is slid under it). Reported per guidance
// scale: the mean distance to the nearest clip with the same label ("same_mm") and with another
// label ("other_mm"), and top-1 retrieval (nearest clip has the same label). The same numbers for
// one real clip per label against the others ("real_reference") show what a perfect generator
// would score. With samples_per_label > 1 each label is generated that many times (consecutive
// seeds) and every generated motion counts once.
struct DiffusionEvalOptions {
    std::filesystem::path model_dir, data_dir;
    std::string split            = "test";
    std::vector<double> guidance = {1.5, 2.5, 3.5, 5.5};
    bool ddpm                    = false;
    int steps                    = 50;
    int n_frames                 = 96;
    int window                   = 40;
    uint64_t seed                = 0;
    int threads                  = 0;
    int max_labels               = 0;  // 0: all labels of the split
    int samples_per_label        = 1;  // seeds seed, seed + 1, ...: averages out sampling noise
    // Writes features and joints npy of n_write labels spread evenly over the label list, at
    // write_guidance and the first seed, to samples_dir.
    std::filesystem::path samples_dir;
    int n_write           = 5;
    double write_guidance = 2.5;
};

// The report as a JSON document.
std::string evaluate_diffusion(const DiffusionEvalOptions& options);

}  // namespace phasefusion::eval
