// Which BLAS libtorch runs on, and how fast: matrix products of a few sizes on the configured
// threads. Prints one JSON object on stdout: {"name", "blas_library", "threads", "cases": [...]}.
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/runtime.h"

namespace {

// The shared objects mapped into this process whose names say BLAS.
std::vector<std::string> loaded_blas_libraries() {
    std::ifstream maps("/proc/self/maps");
    std::vector<std::string> libs;
    for (std::string line; std::getline(maps, line);) {
        auto slash = line.find('/');
        if (slash == std::string::npos) continue;
        std::string path = line.substr(slash);
        if (path.find(".so") == std::string::npos) continue;
        if ((path.find("blas") != std::string::npos || path.find("lapack") != std::string::npos) &&
            std::find(libs.begin(), libs.end(), path) == libs.end())
            libs.push_back(path);
    }
    return libs;
}

}  // namespace

int main(int argc, char** argv) {
    phasefusion::ensure_runtime_environment(argc, argv);
    torch::NoGradGuard no_grad;
    int threads = phasefusion::runtime_threads();
    torch::set_num_threads(threads);
    torch::manual_seed(0);

    nlohmann::json out{{"name", "torch_blas"}, {"threads", torch::get_num_threads()}};
    nlohmann::json cases = nlohmann::json::array();
    for (int n : {256, 512, 1024}) {
        auto a = torch::randn({n, n});
        auto b = torch::randn({n, n});
        auto c = torch::mm(a, b);  // warm-up, also maps the BLAS library
        std::vector<double> ms;
        for (int rep = 0; rep < 7; ++rep) {
            auto t0 = std::chrono::steady_clock::now();
            c       = torch::mm(a, b);
            ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(ms.begin(), ms.end());
        double median = ms[ms.size() / 2];
        cases.push_back({{"n", n},
                         {"median_ms", median},
                         {"p90_ms", ms[ms.size() * 9 / 10]},
                         {"gflops", 2.0 * n * n * n / (median * 1e6)}});
    }
    out["cases"]        = cases;
    nlohmann::json libs = nlohmann::json::array();
    for (const auto& l : loaded_blas_libraries()) libs.push_back(l);
    out["blas_libraries"] = libs;
    std::cout << out.dump() << "\n";
    return 0;
}
