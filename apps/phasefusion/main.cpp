// `phasefusion`: the torch-free front end (issue 19). It runs generation and the data tools itself
// and hands the training commands to `phasefusion-torch` beside it (command.h).
#include "cli_driver.h"
#include "torch_executable.h"

int main(int argc, char** argv) {
    return phasefusion::cli::run_cli(argc, argv, {"phasefusion", phasefusion::cli::run_in_torch_executable});
}
