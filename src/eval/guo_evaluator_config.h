#pragma once

// GuoEvaluatorConfig, torch-free so that CLI files and configs read it without libtorch headers.
// The evaluator itself is guo_evaluator.h (which includes this); the methods live in
// guo_evaluator.cpp.
#include <string>

namespace phasefusion::eval {

// Defaults are the official t2m hyperparameters (EvaluatorModelWrapper; kit: dim_pose 251).
struct GuoEvaluatorConfig {
    int dim_pose = 263, dim_word = 300, dim_pos_ohot = 15, dim_text_hidden = 512, dim_motion_hidden = 1024,
        dim_coemb_hidden = 512, dim_movement_enc_hidden = 512, dim_movement_latent = 512, unit_length = 4,
        max_text_len = 20, max_motion_length = 196;

    // BadInput naming the field. unit_length must be 4 (the movement encoder's two stride-2
    // convolutions), dim_pos_ohot 15 (the POS categories of guo_evaluator.h).
    void validate(const std::string& source = "config") const;
    std::string to_json() const;
    // Strict: a JSON object, every key known, integers only; missing keys keep their defaults.
    static GuoEvaluatorConfig from_json(const std::string& text, const std::string& source);
};

}  // namespace phasefusion::eval
