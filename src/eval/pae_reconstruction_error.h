#pragma once

#include <vector>

#include "motion/feature_frames.h"

namespace phasefusion::phase {
class PhaseCodec;
}

namespace phasefusion::eval {

// The paper's transition metric (section 4, "Pose condition-based phase transitions", fig. 5): a
// window of motion goes through the PAE's encoder and decoder, and the closer the reconstruction,
// the more the window looks like the motion the PAE was trained on, so a join that is a good
// transition reconstructs well. As the PAE sees a training window: the best primary segment of
// eq. 1 (the PAE's own segment config and statistics), resampled to the encoder's input, decoded
// with the time control of eq. 2 and 3 over the window.
//
// `window` holds raw features [T, D] (T >= 2, D the PAE's); returns per frame the mean over joints
// of the distance (metres) between the root-relative joints (heading frame, the PAE's MPJPE) of the
// window and of its reconstruction. Needs a PAE with its encoder (a model folder's pae.pfb, not the
// decoder-only PAE of a packed model file).
std::vector<double> pae_reconstruction_error(const phase::PhaseCodec& pae,
                                             const motion::FeatureFrames& window);

}  // namespace phasefusion::eval
