#pragma once

// Torch versions of the HumanML3D feature maths, for losses and evaluation. Only phase/ (and later
// diffusion/) sources include this header.
#include <torch/torch.h>

#include "motion/hml_layout.h"

namespace phasefusion::phase {

// recover_from_ric, differentiable: features [B, T, D] (not normalised) -> joints [B, T, J, 3].
// Same maths as motion::recover_from_ric, checked against it in the tests.
torch::Tensor recover_from_ric_torch(const torch::Tensor& features, const motion::HmlLayout& layout);

// Root-relative joints in the heading frame straight from the ric slice: [B, T, D] -> [B, T, J, 3]
// with the root at the origin (ric keeps absolute height, so the root height is subtracted).
torch::Tensor root_relative_joints(const torch::Tensor& features, const motion::HmlLayout& layout);

// MPJPE per frame: the mean over the J joints of the Euclidean distance (metres) between the joints
// of two feature tensors [B, T, D] (not normalised) -> [B, T]. Root-relative (heading frame, root
// included as a zero joint: the PAE's reported MPJPE) or global (each trajectory recovered).
enum class JointFrame { RootRelative, Global };
torch::Tensor mpjpe_per_frame(const torch::Tensor& a, const torch::Tensor& b, const motion::HmlLayout& layout,
                              JointFrame frame);

}  // namespace phasefusion::phase
