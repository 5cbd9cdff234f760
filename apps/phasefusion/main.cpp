// `phasefusion`: the front end (issue 19). It runs generation and the data tools itself, without
// libtorch, and hands the training commands to `phasefusion-torch` and `serve` to
// `phasefusion-serve` beside it (command.h).
#include "cli_driver.h"
#include "companion_executable.h"

int main(int argc, char** argv) {
    return phasefusion::cli::run_cli(
        argc, argv,
        {"phasefusion", [](const phasefusion::cli::CommandInfo& c, const std::vector<std::string>& args) {
             phasefusion::cli::run_in(c.executable, args);
         }});
}
