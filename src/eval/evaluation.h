#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/text_to_motion.h"

namespace phasefusion::eval {

// The paper's table 1 on our data (`phasefusion evaluate`), Guo et al.'s protocol: per replication,
// every clip of the split with one of its captions (drawn per replication), motion generated at
// the clip's length (1x) or 3x the length, evaluating the last clip-length window (the paper's 3x
// rows): "repetition" repeats the phase signal of one sampling (paper 3.4, phase repetition),
// "generative" chains three samplings of the caption, each from the pose the one before ends in
// (generate --then). Rows: real motion (its FID between two random halves of the split) and each
// (length, mode); metrics from src/eval/text_motion_metrics.h: R-precision top 1/2/3 (batches of
// 32, drop_last), MM-Dist, FID against the real embeddings, Diversity (min(300, N - 1) pairs), and
// MultiModality (mm_repeats samples of mm_captions captions, mm_repeats / 2 pairs); mean and 95 %
// confidence interval (1.96 std / sqrt(R)) over replications. Then the transition table.
struct EvaluationOptions {
    std::filesystem::path model, evaluator, data_dir;
    std::string split              = "test";
    std::vector<int> lengths       = {1, 3};
    std::vector<std::string> modes = {"repetition", "generative"};
    std::vector<double> guidance   = {2.5};                   // a sweep: one table per value
    std::vector<int> steps         = {model::kDefaultSteps};  // a sweep: one table per value
    int replications               = 3;
    uint64_t seed                  = 0;
    int max_clips                  = 0;  // 0: all
    int mm_captions                = 16;
    int mm_repeats                 = 10;
    int threads                    = 0;
    bool quiet                     = false;
    // The transition table (transition_evaluation.h) over this many caption pairs of the split, at
    // the first guidance and steps; 0: none. `pae`: a PAE with its encoder for the paper's
    // reconstruction metric (empty: MODEL/pae.pfb when the model is a folder, else no such column).
    int transition_pairs = 32;
    int transition_loops = 16;
    std::filesystem::path pae;
    // docs/control.md: "" generates from the caption alone and scores the model's features; the others
    // score features extracted from the output joints (motion/hml_features.h) of 1x repetition
    // takes: "joints" (no constraint, the reference for the next two), "path" (each take along its
    // real clip's root path, with the clip's times) and "keyframe" (the clip's middle pose met).
    std::string control;
};

struct EvaluationReport {
    std::string json;
    std::string markdown;  // the paper's layout
};

EvaluationReport evaluate(const EvaluationOptions& options);

}  // namespace phasefusion::eval
