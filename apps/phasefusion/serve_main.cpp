// `phasefusion-serve`: the HTTP server, which `phasefusion serve` runs (command.h).
#include <filesystem>

#include "cli_driver.h"

int main(int argc, char** argv) {
    // "phasefusion" when the front end started it (its usage lines are the user's command).
    const std::string name =
        argc > 0 ? std::filesystem::path(argv[0]).filename().string() : "phasefusion-serve";
    return phasefusion::cli::run_cli(argc, argv, {name, {}});
}
