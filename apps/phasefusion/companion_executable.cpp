#include "companion_executable.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "core/runtime.h"

namespace phasefusion::cli {

namespace fs = std::filesystem;

fs::path companion_executable(Executable e) {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return (ec ? fs::path(".") : self.parent_path()) / executable_name(e);
}

void run_in(Executable e, const std::vector<std::string>& args) {
    const fs::path exe = companion_executable(e);
    auto word = std::find_if(args.begin(), args.end(), [](const std::string& a) { return a[0] != '-'; });
    const std::string command = word == args.end() ? "" : *word;
    if (!fs::exists(exe) && e == Executable::Torch)
        throw Error(ErrorKind::BadInput, Where{},
                    fmt::format("'{}' runs on libtorch, and this build has none (no {}): install it with "
                                "scripts/install-deps.sh, then `make build` (CMake: -DPF_WITH_TORCH=ON)",
                                command, exe.string()));
    if (!fs::exists(exe))
        throw Error(ErrorKind::BadInput, Where{},
                    fmt::format("'{}' runs in {}, which is not built: cmake --build build --target {}",
                                command, exe.string(), executable_name(e)));
    // libgomp and OpenBLAS read these once, as they load: set here, they need no re-exec there.
    set_runtime_environment();
    std::string argv0 = "phasefusion";
    std::vector<char*> argv{argv0.data()};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    throw Error(ErrorKind::Io, Where{exe.string(), 0, ""},
                fmt::format("cannot run it: {}", std::strerror(errno)));
}

}  // namespace phasefusion::cli
