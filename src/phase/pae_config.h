#pragma once

#include <string>

#include "phase/segments.h"

namespace phasefusion::phase {

enum class PAEKind {
    Periodic,   // ours (paper 3.2): fixed integer frequencies, eq. 2 on [ts, te], eq. 3 ramps outside
    DeepPhase,  // Starke et al. 2022: learned frequencies from an FFT of a conv latent (table-2 baseline)
};

// Everything that defines a PAE and how it is trained; stored in every model file.
struct PAEConfig {
    PAEKind kind = PAEKind::Periodic;
    // Signal (paper 3.2, table 2).
    int n_phases      = 128;
    int max_frequency = 30;
    bool sin_only     = false;
    // Encoder E: input conv over the primary segment resampled to encoder_frames, then a 4-layer MLP.
    int encoder_frames   = 64;
    int encoder_channels = 32;
    int encoder_hidden   = 1024;
    // Dropout after each hidden layer of the encoder MLP (0: none, and no Dropout modules, so model
    // files written before this field keep their parameter names).
    double encoder_dropout = 0.0;
    // Decoder D: 4 conv layers over the signal.
    int decoder_channels = 256;
    int decoder_kernel   = 5;
    // DeepPhase baseline: latent channels (phases) and conv kernel.
    int deepphase_phases = 8;
    int deepphase_kernel = 25;
    // Data.
    int window_frames = 96;  // training windows, frames at the dataset fps
    int window_stride = 48;
    int min_frames    = 16;     // shorter clips are left out
    bool mirror       = false;  // train on every clip and its left/right mirror (motion/hml_mirror)
    double fps        = 20.0;
    // Loss (eq. 4): feature MSE + lambda_local * root-relative joints + lambda_global * FK joints.
    double lambda_local  = 1.0;
    double lambda_global = 0.0;
    // Optimisation.
    int batch_size       = 32;
    double lr_max        = 3e-4;
    double lr_min        = 1e-5;
    int steps            = 20000;  // cosine schedule length; training may stop earlier on time
    double time_budget_s = 0;      // 0: no limit
    int validate_every   = 250;
    int checkpoint_every = 250;
    int seed             = 1234;
    int threads          = 0;  // 0: all cores
    SegmentConfig segments;

    // BadInput naming the first bad field.
    void validate() const;
    std::string to_json() const;
    // Strict: unknown keys are an error naming the key; missing keys keep their defaults.
    static PAEConfig from_json(const std::string& text, const std::string& source);
    int signal_channels() const { return sin_only ? n_phases : 2 * n_phases; }
};

}  // namespace phasefusion::phase
