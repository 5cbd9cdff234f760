#include "command.h"

namespace phasefusion::cli {

RunFn setup_features(CLI::App& app);
RunFn setup_recover(CLI::App& app);
RunFn setup_import(CLI::App& app);
RunFn setup_merge(CLI::App& app);
RunFn setup_render(CLI::App& app);
RunFn setup_info(CLI::App& app);
RunFn setup_export(CLI::App& app);
RunFn setup_plot_loss(CLI::App& app);
RunFn setup_tokenize(CLI::App& app);
RunFn setup_metrics(CLI::App& app);
RunFn setup_generate(CLI::App& app);
#ifdef PF_HAVE_TORCH
RunFn setup_train_pae(CLI::App& app);
RunFn setup_recon(CLI::App& app);
RunFn setup_ablate_pae(CLI::App& app);
RunFn setup_segments(CLI::App& app);
RunFn setup_encode_text(CLI::App& app);
RunFn setup_train_diffusion(CLI::App& app);
RunFn setup_sample(CLI::App& app);
RunFn setup_serve(CLI::App& app);
RunFn setup_pack_model(CLI::App& app);
RunFn setup_eval_generate(CLI::App& app);
RunFn setup_eval_compose(CLI::App& app);
RunFn setup_evaluate(CLI::App& app);
RunFn setup_eval_diffusion(CLI::App& app);
RunFn setup_train_evaluator(CLI::App& app);
#endif

const std::vector<CommandSpec>& all_commands() {
    static const std::vector<CommandSpec> commands = {
        {"generate", "Text -> motion (BVH, features npy or joints JSON): prompts in sequence, loops, any fps",
         setup_generate},
#ifdef PF_HAVE_TORCH
        {"serve", "An HTTP server: generate, endless streams with new prompts, the viewer (docs/serve.md)",
         setup_serve},
#endif
        {"import", "A folder of BVH files + a labels TSV -> a dataset folder in HumanML3D's layout",
         setup_import},
        {"merge",
         "Several dataset folders -> one (splits kept per source, Mean/Std over the merged train split)",
         setup_merge},
        {"info", "Describe a dataset folder, a motion npy, a BVH or a model file (licence, vocabulary)",
         setup_info},
        {"export", "Features or joint positions npy -> BVH (for Blender, Unity, Unreal)", setup_export},
#ifdef PF_HAVE_TORCH
        {"train-pae", "Train the periodic phase autoencoder (paper 3.2) on a dataset folder",
         setup_train_pae},
        {"segments", "Primary segments (eq. 1) of every clip, and frame-distance PNGs", setup_segments},
        {"recon", "Reconstruction error (MPJPE, feature MSE) of a trained PAE on a split", setup_recon},
        {"ablate-pae", "Train the table-2 PAE variants under one budget and print the table",
         setup_ablate_pae},
        {"encode-text", "Check a CLIP archive: a caption's text feature dim and norm, or the vector",
         setup_encode_text},
        {"train-diffusion", "Train the text-conditioned phase-parameter diffusion model (paper 3.3)",
         setup_train_diffusion},
        {"pack-model", "Pack a training folder (pae.pfb + diffusion.pfb) into one model file for generate",
         setup_pack_model},
        {"eval-generate",
         "Per label: predicted vs real timing, heading drift and speed; nearest clips of prompts",
         setup_eval_generate},
        {"eval-compose", "Joins, start poses, loops, fps and tempo of generated motion against real joins",
         setup_eval_compose},
        {"evaluate",
         "The paper's table 1 with a Guo et al. evaluator: R-precision, FID, MM-Dist, Diversity, "
         "MultiModality at 1x and 3x",
         setup_evaluate},
        {"sample", "Text (and a start pose) -> motion features with the trained diffusion model (paper 3.4)",
         setup_sample},
        {"eval-diffusion",
         "Text-motion agreement of a diffusion model on a labelled split, per guidance scale",
         setup_eval_diffusion},
        {"train-evaluator",
         "Train Guo et al.'s text-motion matching evaluator (R-precision, FID) on a dataset folder",
         setup_train_evaluator},
#endif
        {"features", "Joint positions npy [T, J, 3] -> HumanML3D features npy [T-1, 263|251]",
         setup_features},
        {"recover", "HumanML3D features npy [T, 263|251] -> joint positions npy [T, J, 3]", setup_recover},
        {"render", "A motion (generate's .json, joints or features npy) -> a PNG strip of poses",
         setup_render},
        {"plot-loss", "Train and validation loss against step from a training log, as a PNG",
         setup_plot_loss},
        {"tokenize", "A caption -> CLIP token ids (openai/CLIP's BPE, exactly), as a line on stdout",
         setup_tokenize},
        {"metrics",
         "Guo et al. text-to-motion metrics (R-precision, MM-Dist, FID, diversity) on stored arrays",
         setup_metrics},
    };
    return commands;
}

}  // namespace phasefusion::cli
