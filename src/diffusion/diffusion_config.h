#pragma once

#include <string>

namespace phasefusion::diffusion {

enum class ScheduleKind {
    Linear,  // Ho et al. 2020: betas linear in [1e-4, 0.02] (scaled by 1000 / n_steps)
    Cosine,  // Nichol & Dhariwal 2021: alpha_bar(u) = cos((u + 0.008) / 1.008 * pi / 2)^2 (MDM's default)
};

// Everything that defines the phase-parameter diffusion model (paper 3.3) and how it is trained;
// stored in every diffusion.pfb. The defaults are the CPU configuration (it trains in minutes on 2
// cores); paper() is the paper's 4.1 configuration. Torch-free so the CLI and fuzzers can read it.
struct DiffusionConfig {
    // Noise schedule (MDM: cosine, 1000 steps).
    ScheduleKind schedule = ScheduleKind::Cosine;
    int diffusion_steps   = 1000;
    // Denoiser T(j, c, n, X^n): a transformer encoder over [step, text, pose, 3 latent rows].
    int d_model    = 256;
    int n_layers   = 4;
    int n_heads    = 4;
    int ff_dim     = 512;
    double dropout = 0.1;
    // Text encoder: "builtin" (trained with the denoiser) or "clip" (frozen CLIP ViT-B/32 text tower).
    std::string text_encoder = "builtin";
    int text_dim             = 256;  // builtin: feature size (CLIP: taken from the archive, 512)
    int text_layers          = 2;
    int text_heads           = 4;
    int text_ff_dim          = 512;
    int text_max_tokens      = 32;
    int text_min_count       = 1;  // words seen fewer times in the training captions map to <unk>
    // builtin: 0 learns word embeddings from the captions alone; > 0 uses frozen pre-trained word
    // vectors of this size (GloVe 100-d, text/word_vectors.h), read at training time from
    // text_word_vectors and stored in the model, with the text_vocab_top most frequent words beside
    // the captions' own, so that words the captions never had still mean something.
    int text_word_dim             = 0;
    std::string text_word_vectors = "";  // "" : text::default_word_vectors_file()
    int text_vocab_top            = 20000;
    // Timing head: predicts from the text the primary segment's period (te - ts) and the lead-in and
    // lead-out (the eq. 3 ramps) of the training windows, so generation keeps each prompt's cadence.
    bool timing_head     = false;
    double lambda_timing = 1.0;
    // Train on every clip's left/right mirror too, its captions with left and right swapped.
    bool mirror = false;
    // Classifier-free guidance training: condition dropout, separately for text and pose.
    double p_drop_text = 0.1;
    double p_drop_pose = 0.1;
    // Loss: ||X^0_hat - X^0||^2 (normalised latent) + lambda_motion ||D(S(X^0_hat)) - D(S(X^0))||^2.
    double lambda_motion = 1.0;
    // Rows of each batch that also get the motion term (0: all). Decoding 96-frame windows twice and
    // back-propagating through the decoder costs several times the denoiser step on the CPU; a
    // quarter of the batch keeps its gradient signal at a quarter of the price.
    int motion_rows = 16;
    // Optimisation (paper: batch 128, lr 1e-4 decayed to 1e-6).
    int batch_size       = 64;
    double lr_max        = 2e-4;
    double lr_min        = 1e-6;
    int warmup_steps     = 100;
    int steps            = 20000;  // cosine lr schedule length; training may stop earlier on time
    double time_budget_s = 0;      // 0: no limit
    int validate_every   = 250;
    int checkpoint_every = 250;
    int seed             = 1234;
    int threads          = 0;  // 0: all cores

    static DiffusionConfig paper();
    // BadInput naming the first bad field.
    void validate() const;
    std::string to_json() const;
    // Strict: unknown keys are an error naming the key; missing keys keep their defaults.
    static DiffusionConfig from_json(const std::string& text, const std::string& source);
};

}  // namespace phasefusion::diffusion
