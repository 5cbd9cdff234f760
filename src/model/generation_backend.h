#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "infer/phase_sampler.h"
#include "text/word_vocabulary.h"

namespace phasefusion::model {

// The narrow face the text-to-motion pipeline (text_to_motion.h) needs of a model, so that its
// composition logic (segments, joins, blending, fps, loops, the root) exists once and runs on either
// runtime: the torch-free one (infer_backend.h, what generate uses) or libtorch's (torch_backend.h,
// for the training-side tools and the exactness tests). Signals are time-major, [G, T, C].
class GenerationBackend {
  public:
    virtual ~GenerationBackend() = default;

    virtual int n_phases() const                           = 0;
    virtual int feature_dim() const                        = 0;
    virtual int signal_channels() const                    = 0;
    virtual int diffusion_steps() const                    = 0;  // what DDPM runs
    virtual std::string text_encoder() const               = 0;  // "builtin" or "clip"
    virtual const text::WordVocabulary* vocabulary() const = 0;  // nullptr: none (CLIP)
    virtual void set_threads(int n) const                  = 0;

    virtual std::vector<float> text_feature(const std::string& text) const = 0;  // [C]
    struct Timing {
        double period = 0, lead_in = 0, lead_out = 0;  // model frames, as the head says (unclamped)
    };
    virtual Timing predict_timing(const std::string& text) const = 0;
    // X [3, M] (a, p, o) for one prompt, from a raw start pose [D] or none (empty).
    virtual std::vector<float> sample_phase_params(const std::string& text,
                                                   const std::vector<float>& raw_pose,
                                                   const infer::SamplingOptions& options) const = 0;
    // The phase signal of X [3, M] at k, periodic [G, T] -> [G, T, C].
    virtual std::vector<float> signal(const std::vector<float>& X, const std::vector<float>& k,
                                      const std::vector<uint8_t>& periodic, int G, int T) const = 0;
    // Signal [G, T, C] -> raw features [G, T, D].
    virtual std::vector<float> decode_signal(const std::vector<float>& signal, int G, int T) const = 0;
    // How many signal rows on each side an output row of decode_signal depends on.
    virtual int receptive_radius() const = 0;
};

}  // namespace phasefusion::model
