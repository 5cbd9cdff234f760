#include "diffusion/guidance.h"

#include <torch/torch.h>

namespace phasefusion::diffusion {

Condition Condition::without(bool drop_text, bool drop_pose) const {
    Condition c = *this;
    if (drop_text) c.keep_text = torch::zeros_like(keep_text);
    if (drop_pose) c.keep_pose = torch::zeros_like(keep_pose);
    return c;
}

Condition Condition::cat(const Condition& a, const Condition& b) {
    return {torch::cat({a.text, b.text}), torch::cat({a.pose, b.pose}),
            torch::cat({a.keep_text, b.keep_text}), torch::cat({a.keep_pose, b.keep_pose})};
}

torch::Tensor guided_x0(const X0Predictor& predict, const torch::Tensor& x_n, const torch::Tensor& n,
                        const Condition& cond, const GuidanceOptions& options) {
    if (options.mode == GuidanceMode::Off) return predict(x_n, n, cond);
    if (options.pose_scale >= 0 && cond.keep_pose.defined() && cond.keep_pose.any().item<bool>()) {
        const Condition text_only = cond.without(false, true), uncond = cond.without(true, true);
        torch::Tensor x0_jc, x0_c, x0_u;
        if (options.mode == GuidanceMode::Batched) {
            auto all        = predict(torch::cat({x_n, x_n, x_n}), torch::cat({n, n, n}),
                                      Condition::cat(Condition::cat(cond, text_only), uncond));
            const int64_t B = x_n.size(0);
            x0_jc           = all.slice(0, 0, B);
            x0_c            = all.slice(0, B, 2 * B);
            x0_u            = all.slice(0, 2 * B, 3 * B);
        } else {
            x0_jc = predict(x_n, n, cond);
            x0_c  = predict(x_n, n, text_only);
            x0_u  = predict(x_n, n, uncond);
        }
        // Rows without a pose: x0_jc == x0_c, and this is the two-pass formula.
        return x0_u + options.scale * (x0_c - x0_u) + options.pose_scale * (x0_jc - x0_c);
    }
    const Condition uncond = cond.without(true, !options.uncond_keeps_pose);
    torch::Tensor x0_cond, x0_uncond;
    if (options.mode == GuidanceMode::Batched) {
        auto both       = predict(torch::cat({x_n, x_n}), torch::cat({n, n}), Condition::cat(cond, uncond));
        const int64_t B = x_n.size(0);
        x0_cond         = both.slice(0, 0, B);
        x0_uncond       = both.slice(0, B, 2 * B);
    } else {
        x0_cond   = predict(x_n, n, cond);
        x0_uncond = predict(x_n, n, uncond);
    }
    return x0_uncond + options.scale * (x0_cond - x0_uncond);
}

}  // namespace phasefusion::diffusion
