// The commands `phasefusion` runs itself (command.h).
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
RunFn setup_sample(CLI::App& app);

const std::vector<CommandSetup>& linked_commands() {
    static const std::vector<CommandSetup> commands = {
        {"generate", setup_generate},   {"import", setup_import},     {"merge", setup_merge},
        {"info", setup_info},           {"export", setup_export},     {"sample", setup_sample},
        {"features", setup_features},   {"recover", setup_recover},   {"render", setup_render},
        {"plot-loss", setup_plot_loss}, {"tokenize", setup_tokenize}, {"metrics", setup_metrics},
    };
    return commands;
}

}  // namespace phasefusion::cli
