#include "compose/time_grid.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::compose {

TimeGrid plan_time_grid(int n_frames, const SegmentTiming& timing) {
    PF_EXPECT_INPUT(n_frames >= 1, (Where{"", 0, "frames"}), "must be >= 1, got {}", n_frames);
    PF_EXPECT_INPUT(std::isfinite(timing.period) && timing.period >= 1, (Where{"", 0, "period"}),
                    "must be a number of frames >= 1, got {}", timing.period);
    const double P = timing.period;
    double in      = std::isfinite(timing.lead_in) ? std::max(0.0, timing.lead_in) : 0.0;
    double out     = std::isfinite(timing.lead_out) ? std::max(0.0, timing.lead_out) : 0.0;
    const int last = n_frames - 1;
    // Room for the ramps beside one whole period.
    const double room = std::max(0.0, last - P);
    if (in + out > room) {
        const double f = in + out > 0 ? room / (in + out) : 0;
        in *= f;
        out *= f;
    }
    TimeGrid g;
    g.k.assign(n_frames, 0.f);
    g.periodic.assign(n_frames, 0);
    int ts = static_cast<int>(std::lround(in));
    // Rounded together, so that two ramps rounding up (14.5 + 14.5) cannot take a frame from the
    // one period they were shrunk to leave room for; never longer than the lead-out alone rounds to.
    int lo = std::min(static_cast<int>(std::lround(out)), static_cast<int>(std::lround(in + out)) - ts);
    if (lo == 0 || last - ts - lo < 1) {
        // Open periodic part: cycles run to the end (no lead-out to meet).
        lo         = 0;
        g.ts       = std::min(ts, last);
        g.te       = last;
        g.period   = P;
        g.n_cycles = 0;
    } else {
        const int avail = last - ts - lo;
        const int n     = std::max(1, static_cast<int>(std::floor(avail / P)));
        const int span  = std::min(avail, static_cast<int>(std::lround(n * P)));
        // The frames left over go to the ramps in proportion to their lengths.
        const int rest   = avail - span;
        const int add_in = in + out > 0 ? static_cast<int>(std::lround(rest * in / (in + out))) : rest / 2;
        g.ts             = ts + add_in;
        g.te             = g.ts + span;
        g.n_cycles       = n;
        g.period         = static_cast<double>(span) / n;
    }
    g.n_frames = n_frames;
    for (int t = 0; t < n_frames; ++t) {
        const GridPoint p = time_grid_at(g, t);
        g.k[t]            = p.k;
        g.periodic[t]     = p.periodic ? 1 : 0;
    }
    return g;
}

GridPoint time_grid_at(const TimeGrid& g, double t) {
    const int last = g.n_frames - 1;
    if (t < g.ts && g.ts > 0) return {static_cast<float>(t / g.ts), false};
    if (t <= g.te || g.te >= last) return {static_cast<float>((t - g.ts) / g.period), true};
    return {static_cast<float>((last - t) / (last - g.te)), false};
}

TimeGrid loop_time_grid(int n_frames, double period) {
    PF_EXPECT_INPUT(n_frames >= 1, (Where{"", 0, "frames"}), "must be >= 1, got {}", n_frames);
    PF_EXPECT_INPUT(std::isfinite(period) && period >= 1, (Where{"", 0, "period"}),
                    "must be a number of frames >= 1, got {}", period);
    TimeGrid g;
    g.n_frames = n_frames;
    g.ts       = 0;
    g.te       = n_frames - 1;
    g.period   = period;
    g.n_cycles = static_cast<int>(std::lround(n_frames / period));
    g.k.resize(n_frames);
    g.periodic.assign(n_frames, 1);
    for (int t = 0; t < n_frames; ++t) g.k[t] = time_grid_at(g, t).k;
    return g;
}

}  // namespace phasefusion::compose
