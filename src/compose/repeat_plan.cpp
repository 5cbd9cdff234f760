#include "compose/repeat_plan.h"

#include <algorithm>

#include "core/error.h"

namespace phasefusion::compose {

RepeatPlan plan_repeats(int n_rows, const std::vector<RepeatRun>& runs, int radius) {
    PF_CHECK(n_rows >= 0 && radius >= 0, "plan_repeats: {} rows, radius {}", n_rows, radius);
    std::vector<int> from(n_rows);  // the lattice row whose output each row takes
    for (int m = 0; m < n_rows; ++m) from[m] = m;
    std::vector<char> keep(n_rows, 1);
    for (const RepeatRun& run : runs) {
        PF_CHECK(run.period >= 1 && 0 <= run.begin && run.begin <= run.end && run.end <= n_rows,
                 "plan_repeats: run [{}, {}) of period {} in {} rows", run.begin, run.end, run.period,
                 n_rows);
        const int P = run.period, R = radius;
        // Rows [first, first + P) are the source cycle: their receptive fields lie inside the run, and
        // they are at least R rows before the cut. Rows [first + P, last) copy from it; the cut leaves
        // out [first + P + R, last - R), so that every decoded row beside it has a copy to take.
        const int first = run.begin + R, last = run.end - R;
        const int cut_begin = first + P + R, cut_end = last - R;
        if (cut_end - cut_begin < P) continue;
        for (int m = cut_begin; m < cut_end; ++m) keep[m] = 0;
        for (int m = first + P; m < last; ++m) from[m] = first + (m - first) % P;
    }
    RepeatPlan plan;
    std::vector<int> index(n_rows, -1);
    for (int m = 0; m < n_rows; ++m)
        if (keep[m]) {
            index[m] = static_cast<int>(plan.decoded.size());
            plan.decoded.push_back(m);
        }
    plan.source.resize(n_rows);
    for (int m = 0; m < n_rows; ++m) plan.source[m] = index[from[m]];
    return plan;
}

}  // namespace phasefusion::compose
