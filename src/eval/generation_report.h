#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::eval {

// What a model file generates against the data it was trained on, per label (a clip's first
// caption), as `phasefusion eval-generate` prints it:
//  - timing: the period, lead-in and lead-out the timing head predicts for the label vs the median
//    of the label's training windows (best segment of each window), frames;
//  - root: heading change (degrees per 10 s, from the hips' and shoulders' facing) and mean
//    horizontal pelvis speed (m/s) of generated motion (several seeds) vs the label's real clips;
//  - prompts: for free-form prompts (not training captions), the label of the nearest real clip,
//    by the smallest mean per-joint distance of root-relative joints (the features' ric slice,
//    heading frame) over alignments of a `window`-frame stretch against each clip.
struct GenerationReportOptions {
    std::filesystem::path model, data_dir;
    std::string split = "train";
    int n_frames      = 200;  // 10 s at 20 fps
    int seeds         = 3;
    uint64_t seed     = 0;
    double guidance   = 2.5;
    int steps         = 50;
    int window        = 40;
    int max_labels    = 0;  // 0: all
    int threads       = 0;
    std::vector<std::string> prompts;
    bool quiet = false;
};

std::string generation_report(const GenerationReportOptions& options);  // JSON

}  // namespace phasefusion::eval
