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
};

}  // namespace phasefusion::serve
