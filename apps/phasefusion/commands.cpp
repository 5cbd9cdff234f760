#include "command.h"

namespace phasefusion::cli {

RunFn setup_features(CLI::App& app);
RunFn setup_recover(CLI::App& app);

const std::vector<CommandSpec>& all_commands() {
    static const std::vector<CommandSpec> commands = {
        {"features", "Joint positions npy [T, J, 3] -> HumanML3D features npy [T-1, 263|251]", setup_features},
        {"recover", "HumanML3D features npy [T, 263|251] -> joint positions npy [T, J, 3]", setup_recover},
    };
    return commands;
}

}  // namespace phasefusion::cli
