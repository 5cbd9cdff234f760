#include "serve/work_budget.h"

#include <fmt/format.h>

#include "compose/frame_clock.h"
#include "model/motion_control.h"

namespace phasefusion::serve {

RequestWork work_of(const model::GenerateRequest& q) {
    RequestWork w;
    // A path's take is fitted over several pipeline runs, each at most as long as the bound.
    const long passes = model::path_passes_bound(q);
    w.denoiser_calls  = static_cast<long>(q.n_samplings()) * q.steps * passes;
    const int n_out   = model::path_take_frames_bound(q);
    const double step = compose::FrameClock{q.fps, q.tempo}.step();
    if (n_out > 0) {
        const compose::LatticePlan plan = compose::plan_lattice(n_out, step);
        w.decoded_rows                  = static_cast<long>(plan.density) * plan.n_m * passes;
    }
    return w;
}

std::optional<std::string> over_budget(const RequestWork& w, const ServeLimits& limits) {
    if (w.denoiser_calls > limits.max_denoiser_calls)
        return fmt::format(
            "{} denoiser calls (prompts x mixes x steps) is over the limit of {} a request "
            "(max_denoiser_calls): fewer prompts, mixes or steps",
            w.denoiser_calls, limits.max_denoiser_calls);
    if (w.decoded_rows > limits.max_decoded_rows)
        return fmt::format(
            "{} decoded frames (model frames x the sub-grids this fps needs) is over the limit of {} a "
            "request (max_decoded_rows): a shorter take, or an fps with fewer sub-grids (20 fps: 1, 40: 2, "
            "30 "
            "and 60: 3, 24: 6, 23: 24)",
            w.decoded_rows, limits.max_decoded_rows);
    return std::nullopt;
}

}  // namespace phasefusion::serve
