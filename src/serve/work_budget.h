#pragma once

#include <optional>
#include <string>

#include "model/text_to_motion.h"
#include "serve/serve_limits.h"

namespace phasefusion::serve {

// What a request costs before it runs, in the two units its time goes to: denoiser calls
// (prompts x mixes x steps) and decoded lattice rows (model frames x the fps's sub-grids,
// compose/frame_clock.h: an fps that does not divide the model's evenly decodes up to 24 of them).
// An upper bound: repetition may decode fewer rows.
struct RequestWork {
    long denoiser_calls = 0;
    long decoded_rows   = 0;
};

RequestWork work_of(const model::GenerateRequest& request);
// A message naming the limit exceeded (the server answers 422 with it); unset within the budget.
std::optional<std::string> over_budget(const RequestWork& work, const ServeLimits& limits);

}  // namespace phasefusion::serve
