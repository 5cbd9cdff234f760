#pragma once

#include <torch/types.h>

#include <functional>

namespace phasefusion::diffusion {

// What the denoiser is conditioned on, one row per sample. A row whose keep_* flag is false sees the
// learned null embedding instead (classifier-free guidance, Ho & Salimans 2022), so one batch can
// mix conditional and unconditional rows.
struct Condition {
    torch::Tensor text;       // [B, C] text features
    torch::Tensor pose;       // [B, P] normalised start pose (any values where keep_pose is false)
    torch::Tensor keep_text;  // [B] bool
    torch::Tensor keep_pose;  // [B] bool

    int64_t batch() const { return text.size(0); }
    // The same rows with text (and pose) replaced by the null embedding.
    Condition without(bool drop_text, bool drop_pose) const;
    static Condition cat(const Condition& a, const Condition& b);  // [Ba + Bb] rows
};

// The network as the samplers see it: X^0 predicted from X^n [B, ...] at steps n [B] (int64).
using X0Predictor =
    std::function<torch::Tensor(const torch::Tensor& x_n, const torch::Tensor& n, const Condition& c)>;

enum class GuidanceMode {
    Off,       // the conditional pass only
    Batched,   // conditional and unconditional rows in one forward of 2B rows
    Separate,  // two forwards of B rows (the reference for the batched path and the benchmark)
};

// x0 = x0_uncond + scale (x0_cond - x0_uncond). The paper's 3.4 contrasts T(j, c) with
// T(null, null): the unconditional pass drops text and pose, unless uncond_keeps_pose (MDM-style
// text-only guidance, which keeps the start pose in both passes).
//
// pose_scale >= 0 guides text and pose with their own weights (compositional guidance, Liu et al.
// 2022), from three passes: x0 = x0(null, null) + scale (x0(null, c) - x0(null, null)) +
// pose_scale (x0(j, c) - x0(null, c)). pose_scale = scale is the paper's formula; smaller values let
// the text win over a start pose whose content (a raised arm) the new prompt does not want, while
// the pose still sets where the motion begins. Rows without a pose get the two-pass formula.
struct GuidanceOptions {
    double scale           = 2.5;
    GuidanceMode mode      = GuidanceMode::Batched;
    bool uncond_keeps_pose = false;
    double pose_scale      = -1;
};

// The guided X^0 prediction [B, ...]; identical (up to float rounding) for Batched and Separate.
torch::Tensor guided_x0(const X0Predictor& predict, const torch::Tensor& x_n, const torch::Tensor& n,
                        const Condition& cond, const GuidanceOptions& options);

}  // namespace phasefusion::diffusion
