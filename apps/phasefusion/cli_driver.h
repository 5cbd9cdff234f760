#pragma once

#include <functional>
#include <string>
#include <vector>

#include "command.h"

namespace phasefusion::cli {

// What differs between the two executables: their name, and what happens to a command of
// command_list() this one does not link.
struct Program {
    std::string name;  // in --help and --version
    // Runs such a command elsewhere with the arguments after argv[0] (the "help CMD" form already
    // rewritten); returns only by throwing. Empty: those commands are not offered at all.
    std::function<void(const CommandInfo& command, const std::vector<std::string>& args)> forward;
};

// The command line of `phasefusion` and `phasefusion-torch`: global flags, the subcommands of
// command_list() with the setups of linked_commands(), parse errors (exit 2, a pointer to --help),
// phasefusion::Error -> its exit code, SIGINT -> 130.
int run_cli(int argc, char** argv, const Program& program);

// The arguments run_cli was given after argv[0], "help CMD" rewritten (for a command that decides
// to forward itself once it has read its flags).
const std::vector<std::string>& invocation_args();

}  // namespace phasefusion::cli
