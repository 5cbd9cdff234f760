#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "command.h"

namespace phasefusion::cli {

// That executable beside the running one (whether or not it exists).
std::filesystem::path companion_executable(Executable e);

// Replaces this process with that executable running `args` (the arguments after argv[0]), with
// the OpenMP environment set; throws BadInput naming what to install or build when this build has
// no such executable, Io when it cannot be started.
[[noreturn]] void run_in(Executable e, const std::vector<std::string>& args);

}  // namespace phasefusion::cli
