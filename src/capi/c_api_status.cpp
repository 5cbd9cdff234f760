#include "capi/c_api_status.h"

#include <exception>
#include <new>

#include "core/error.h"

namespace phasefusion::capi {
namespace {

thread_local std::string t_last_error;

pf_status status_of(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::BadInput:
            return PF_ERROR_BAD_INPUT;
        case ErrorKind::Io:
            return PF_ERROR_IO;
        case ErrorKind::Cancelled:
            return PF_ERROR_CANCELLED;
        case ErrorKind::Internal:
            break;
    }
    return PF_ERROR_INTERNAL;
}

}  // namespace

void set_last_error(std::string message) {
    t_last_error = std::move(message);
}
void clear_last_error() {
    t_last_error.clear();
}
const char* last_error() {
    return t_last_error.c_str();
}

pf_status status_of_current_exception() noexcept {
    try {
        throw;
    } catch (const Error& e) {
        // The CLI's wording (FILE:LINE: field: message), which names the field at fault.
        try {
            set_last_error(e.what());
        } catch (...) {
        }
        return status_of(e.kind());
    } catch (const std::bad_alloc&) {
        try {
            set_last_error("out of memory");
        } catch (...) {
        }
        return PF_ERROR_INTERNAL;
    } catch (const std::exception& e) {
        try {
            set_last_error(e.what());
        } catch (...) {
        }
        return PF_ERROR_INTERNAL;
    } catch (...) {
        try {
            set_last_error("an unknown exception");
        } catch (...) {
        }
        return PF_ERROR_INTERNAL;
    }
}

}  // namespace phasefusion::capi
