#pragma once

#include <string>

#include "phasefusion.h"

namespace phasefusion::capi {

// The boundary between the library's exceptions and the C API's codes: `body` runs, and whatever it
// throws becomes a pf_status with its message kept for pf_last_error() on this thread. Nothing
// crosses into the caller's C frames.
template <class Body>
pf_status guarded(Body&& body) noexcept;

// This thread's message, set by a failed call and cleared by the next call that starts.
void set_last_error(std::string message);
void clear_last_error();
const char* last_error();

pf_status status_of_current_exception() noexcept;

template <class Body>
pf_status guarded(Body&& body) noexcept {
    clear_last_error();
    try {
        body();
        return PF_OK;
    } catch (...) {
        return status_of_current_exception();
    }
}

}  // namespace phasefusion::capi
