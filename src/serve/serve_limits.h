#pragma once

#include <cstddef>

namespace phasefusion::serve {

// What one request may ask of the server. Stricter than the CLI's ranges (compose/timeline.h):
// a request holds a worker for its whole generation, so its length and steps are bounded too.
struct ServeLimits {
    size_t max_body_bytes        = 64 * 1024;
    int max_prompts              = 16;
    size_t max_text_chars        = 300;
    double max_seconds           = 60;   // one prompt
    double max_total_seconds     = 120;  // one request
    double min_fps               = 1;
    double max_fps               = 120;
    int max_steps                = 100;
    int max_streams              = 8;
    int queue_capacity           = 16;  // jobs waiting, beside those running
    int workers                  = 2;
    double request_timeout_s     = 120;
    double stream_idle_timeout_s = 60;
    // The work one request may ask for (serve/work_budget.h), beside its length: the most prompts
    // with mixes at 12 steps, or 4 prompts at the most steps; 120 s at any fps up to 120 whose
    // sub-grids are whole (at most 6 of them), a quarter of that at one that is not.
    long max_denoiser_calls = 400;
    long max_decoded_rows   = 15000;
    // Connections (serve/connection_gate.h): idle and slow ones wait in the gate, not in a thread.
    int max_connections           = 512;
    double request_read_timeout_s = 10;
    double keep_alive_timeout_s   = 5;
};

}  // namespace phasefusion::serve
