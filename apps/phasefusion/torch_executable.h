#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::cli {

// phasefusion-torch beside the running executable (whether or not it exists).
std::filesystem::path torch_executable();

// Replaces this process with phasefusion-torch running `args` (the arguments after argv[0]), with
// the OpenMP environment set; throws BadInput naming what to install when this build has no
// phasefusion-torch, Io when it cannot be started.
[[noreturn]] void run_in_torch_executable(const std::vector<std::string>& args);

}  // namespace phasefusion::cli
