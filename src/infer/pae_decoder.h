#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "infer/weights.h"

namespace phasefusion::infer {

// The periodic PAE's phase signal and decoder (phase/pae_model.h) without libtorch. Signals here
// are time-major, [T, C] (the torch module's [C, T] transposed): the decoder's convolutions then
// read contiguous frames (im2col rows are K neighbouring frames) and write features [T, D] directly.
class PAEDecoder {
  public:
    // PREFIX.decoder.{0,2,4,6}.* and PREFIX.frequencies ("pae."), the statistics at STATS_PREFIX
    // ("" in pae.pfb, "pae." packed). sin_only: the PAE config's field.
    static PAEDecoder read(const io::BundleReader& r, const std::string& prefix,
                           const std::string& stats_prefix, bool sin_only);

    int n_phases() const { return static_cast<int>(frequencies_.size()); }
    int signal_channels() const { return sin_only_ ? n_phases() : 2 * n_phases(); }
    int feature_dim() const { return static_cast<int>(mean_.size()); }
    // Signal rows on each side that one output row depends on: the kernels' half-widths added.
    int receptive_radius() const {
        int r = 0;
        for (const auto& c : layers_) r += c.kernel / 2;
        return r;
    }
    const std::vector<float>& mean() const { return mean_; }
    const std::vector<float>& std() const { return std_; }

    // Eq. 2 where periodic, eq. 3 elsewhere, of X [3, M] at k [T] -> [T, C], float as the module.
    void signal(const float* X, const float* k, const uint8_t* periodic, int T, float* out) const;
    // Signal [T, C] -> raw (de-normalised) features [T, D].
    void decode_signal(const float* signal, int T, float* out) const;

  private:
    struct Conv {
        int in = 0, out = 0, kernel = 0;
        Weights weight;  // [out, kernel, in]: im2col row order (frame-major)
        Weights bias;
    };
    static Conv read_conv(const io::BundleReader& r, const std::string& name);
    // x [T, in] -> y [T, out], replicate padding, as nn.Conv1d(padding K/2, padding_mode replicate).
    // col: the im2col scratch, grown as needed.
    static void conv(const Conv& c, const float* x, int T, float* y, std::vector<float>& col);

    bool sin_only_ = false;
    std::vector<float> frequencies_, mean_, std_;
    std::vector<Conv> layers_;  // ELU between them
};

}  // namespace phasefusion::infer
