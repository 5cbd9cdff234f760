// `phasefusion-torch`: the training side on libtorch, which `phasefusion` runs for those commands
// (command.h). Started by hand, it sets the OpenMP environment and re-executes itself once.
#include <filesystem>

#include "cli_driver.h"
#include "core/runtime.h"

int main(int argc, char** argv) {
    phasefusion::ensure_runtime_environment(argc, argv);
    // "phasefusion" when the front end started it (its usage lines are the user's command).
    const std::string name =
        argc > 0 ? std::filesystem::path(argv[0]).filename().string() : "phasefusion-torch";
    return phasefusion::cli::run_cli(argc, argv, {name, {}});
}
