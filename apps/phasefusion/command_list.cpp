#include "command.h"

namespace phasefusion::cli {

const char* executable_name(Executable e) {
    switch (e) {
        case Executable::Main:
            return "phasefusion";
        case Executable::Torch:
            return "phasefusion-torch";
        case Executable::Serve:
            return "phasefusion-serve";
    }
    return "phasefusion";
}

const std::vector<CommandInfo>& command_list() {
    using enum Executable;
    static const std::vector<CommandInfo> commands = {
        {"generate", "Text -> motion (BVH, features npy or joints JSON): prompts in sequence, loops, any fps",
         Main},
        {"serve", "An HTTP server: generate, endless streams with new prompts, the viewer (docs/serve.md)",
         Serve},
        {"import", "A folder of BVH files + a labels TSV -> a dataset folder in HumanML3D's layout", Main},
        {"merge",
         "Several dataset folders -> one (splits kept per source, Mean/Std over the merged train split)",
         Main},
        {"info", "Describe a dataset folder, a motion npy, a BVH or a model file (licence, vocabulary)",
         Main},
        {"export", "Features or joint positions npy -> BVH (for Blender, Unity, Unreal)", Main},
        {"sample", "Text (and a start pose) -> motion features with a trained model folder (paper 3.4)",
         Main},
        {"train-pae", "Train the periodic phase autoencoder (paper 3.2) on a dataset folder", Torch},
        {"segments", "Primary segments (eq. 1) of every clip, and frame-distance PNGs", Torch},
        {"recon", "Reconstruction error (MPJPE, feature MSE) of a trained PAE on a split", Torch},
        {"ablate-pae", "Train the table-2 PAE variants under one budget and print the table", Torch},
        {"encode-text", "Check a CLIP archive: a caption's text feature dim and norm, or the vector", Torch},
        {"train-diffusion", "Train the text-conditioned phase-parameter diffusion model (paper 3.3)", Torch},
        {"pack-model", "Pack a training folder (pae.pfb + diffusion.pfb) into one model file for generate",
         Torch},
        {"eval-generate",
         "Per label: predicted vs real timing, heading drift and speed; nearest clips of prompts", Torch},
        {"eval-compose", "Joins, start poses, loops, fps and tempo of generated motion against real joins",
         Torch},
        {"evaluate",
         "The paper's table 1 with a Guo et al. evaluator: R-precision, FID, MM-Dist, Diversity, "
         "MultiModality at 1x and 3x",
         Torch},
        {"eval-diffusion",
         "Text-motion agreement of a diffusion model on a labelled split, per guidance scale", Torch},
        {"train-evaluator",
         "Train Guo et al.'s text-motion matching evaluator (R-precision, FID) on a dataset folder", Torch},
        {"features", "Joint positions npy [T, J, 3] -> HumanML3D features npy [T-1, 263|251]", Main},
        {"recover", "HumanML3D features npy [T, 263|251] -> joint positions npy [T, J, 3]", Main},
        {"render", "A motion (generate's .json, joints or features npy) -> a PNG strip of poses", Main},
        {"plot-loss", "Train and validation loss against step from a training log, as a PNG", Main},
        {"tokenize", "A caption -> CLIP token ids (openai/CLIP's BPE, exactly), as a line on stdout", Main},
        {"metrics",
         "Guo et al. text-to-motion metrics (R-precision, MM-Dist, FID, diversity) on stored arrays", Main},
    };
    return commands;
}

}  // namespace phasefusion::cli
