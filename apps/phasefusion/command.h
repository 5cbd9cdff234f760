#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace phasefusion::cli {

// One subcommand: its file registers the options on `app` and returns the function that runs it.
// The run function returns the process exit code; errors are thrown as phasefusion::Error.
using RunFn = std::function<int()>;

struct CommandSpec {
    std::string name;
    std::string summary;
    std::function<RunFn(CLI::App&)> setup;
};

// Every subcommand, in the order `phasefusion --help` lists them.
const std::vector<CommandSpec>& all_commands();

}  // namespace phasefusion::cli
