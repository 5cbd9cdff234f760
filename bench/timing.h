#pragma once

// Wall-clock timing for the benchmark programs: repeat a call, report the order statistics.
#include <algorithm>
#include <chrono>
#include <vector>

namespace phasefusion::bench {

struct Timing {
    double median_ms = 0, p90_ms = 0, min_ms = 0;
    int n = 0;
};

// `reps` timed calls of `fn`, after one untimed call when `warm_up` (first-call allocations and
// lazy initialisation are not what the figures are about).
template <typename Fn>
Timing time_it(Fn&& fn, int reps, bool warm_up = true) {
    if (warm_up) fn();
    std::vector<double> ms;
    for (int i = 0; i < reps; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        fn();
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    return {ms[ms.size() / 2], ms[std::min(ms.size() - 1, (ms.size() * 9) / 10)], ms.front(), reps};
}

}  // namespace phasefusion::bench
