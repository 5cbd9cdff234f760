#include "core/runtime.h"

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <thread>

namespace phasefusion {

int runtime_threads() {
    for (const char* name : {"PHASEFUSION_THREADS", "OMP_NUM_THREADS"}) {
        if (const char* v = std::getenv(name)) {
            int n = std::atoi(v);
            if (n > 0) return n;
        }
    }
    unsigned n = std::thread::hardware_concurrency();
    return n > 0 ? static_cast<int>(n) : 1;
}

bool set_runtime_environment() {
    bool changed = false;
    if (!std::getenv("OMP_WAIT_POLICY")) {
        ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
        changed = true;
    }
    if (!std::getenv("OMP_NUM_THREADS")) {
        ::setenv("OMP_NUM_THREADS", std::to_string(runtime_threads()).c_str(), 1);
        changed = true;
    }
    return changed;
}

void ensure_runtime_environment(int /*argc*/, char** argv) {
    const bool changed    = set_runtime_environment();
    const char* no_reexec = std::getenv("PHASEFUSION_NO_REEXEC");
    if (!changed || (no_reexec && std::string(no_reexec) == "1")) return;
    ::execv("/proc/self/exe", argv);
    // execv only returns on failure: carry on with the environment set for child processes.
}

}  // namespace phasefusion
