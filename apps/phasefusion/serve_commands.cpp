// The command `phasefusion-serve` runs (command.h).
#include "command.h"

namespace phasefusion::cli {

RunFn setup_serve(CLI::App& app);

const std::vector<CommandSetup>& linked_commands() {
    static const std::vector<CommandSetup> commands = {{"serve", setup_serve}};
    return commands;
}

}  // namespace phasefusion::cli
