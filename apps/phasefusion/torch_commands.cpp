// The commands `phasefusion-torch` runs: the training side, on libtorch (command.h). `sample` is
// here too, for models with a CLIP text encoder, which the torch-free runtime cannot read.
#include "command.h"

namespace phasefusion::cli {

RunFn setup_train_pae(CLI::App& app);
RunFn setup_recon(CLI::App& app);
RunFn setup_ablate_pae(CLI::App& app);
RunFn setup_segments(CLI::App& app);
RunFn setup_encode_text(CLI::App& app);
RunFn setup_train_diffusion(CLI::App& app);
RunFn setup_sample(CLI::App& app);
RunFn setup_pack_model(CLI::App& app);
RunFn setup_eval_generate(CLI::App& app);
RunFn setup_eval_compose(CLI::App& app);
RunFn setup_evaluate(CLI::App& app);
RunFn setup_eval_diffusion(CLI::App& app);
RunFn setup_train_evaluator(CLI::App& app);

const std::vector<CommandSetup>& linked_commands() {
    static const std::vector<CommandSetup> commands = {
        {"train-pae", setup_train_pae},
        {"segments", setup_segments},
        {"recon", setup_recon},
        {"ablate-pae", setup_ablate_pae},
        {"encode-text", setup_encode_text},
        {"train-diffusion", setup_train_diffusion},
        {"pack-model", setup_pack_model},
        {"eval-generate", setup_eval_generate},
        {"eval-compose", setup_eval_compose},
        {"evaluate", setup_evaluate},
        {"sample", setup_sample},
        {"eval-diffusion", setup_eval_diffusion},
        {"train-evaluator", setup_train_evaluator},
    };
    return commands;
}

}  // namespace phasefusion::cli
