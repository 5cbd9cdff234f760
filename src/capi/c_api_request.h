#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "model/generate_settings.h"
#include "model/text_to_motion.h"
#include "phasefusion.h"

namespace phasefusion::capi {

// The defaults every front end uses (model/text_to_motion.h, model/generate_settings.h), for a struct
// of `size` bytes: only the fields that size covers are written.
void init_options(pf_options* options, size_t size);
void init_prompt(pf_prompt* prompt, size_t size);

// A caller's struct of its own struct_size as this build's: the fields it covers copied, the
// rest at their defaults (a program built against an older, smaller header). BadInput for a size
// smaller than the size field itself or larger than this build knows (a newer header: its extra
// fields would be ignored without a word).
pf_options read_options(const pf_options* options);
pf_prompt read_prompt(const pf_prompt* prompt, size_t index);

// A request's on_step for a C progress callback: a non-zero answer throws Cancelled, which stops
// the generation at that step. Empty for a NULL callback.
std::function<void(int, int)> progress_step(pf_progress_fn progress, void* user_data);

// The request `generate` would run for these prompts and options (model::request_from_timeline),
// checked against the ranges the CLI and timeline files accept; BadInput naming the field
// ("prompts[1].seconds", "options.fps").
model::GenerateRequest request_of(const pf_prompt* prompts, size_t n_prompts, const pf_options& options,
                                  int feature_dim);

}  // namespace phasefusion::capi
