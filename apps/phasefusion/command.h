#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace phasefusion::cli {

// One subcommand: its file registers the options on `app` and returns the function that runs it.
// The run function returns the process exit code; errors are thrown as phasefusion::Error.
using RunFn   = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App&)>;

// Which executable runs a command. `phasefusion` never loads libtorch (issue 19): it runs the
// generation side itself and hands the training side to `phasefusion-torch` beside it, and `serve`
// to `phasefusion-serve` (cpp-httplib brings OpenSSL and Brotli, 9 ms of every start), so that a
// user types `phasefusion CMD` for everything and pays for a library only where it is used.
enum class Executable { Main, Torch, Serve };

// The file name of each, beside `phasefusion`.
const char* executable_name(Executable e);

struct CommandInfo {
    std::string name;
    std::string summary;
    Executable executable;
};

// Every subcommand of the three executables, in the order `phasefusion --help` lists them. Torch-free,
// so the front end can list and forward the training commands without linking them.
const std::vector<CommandInfo>& command_list();

// The setups one executable links, by command name (commands.cpp for `phasefusion`,
// torch_commands.cpp for `phasefusion-torch`, serve_commands.cpp for `phasefusion-serve`).
struct CommandSetup {
    std::string name;
    SetupFn setup;
};
const std::vector<CommandSetup>& linked_commands();

}  // namespace phasefusion::cli
