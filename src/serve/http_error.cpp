#include "serve/http_error.h"

#include <nlohmann/json.hpp>

namespace phasefusion::serve {

std::string error_body(int status, const std::string& code, const std::string& message) {
    const nlohmann::json j = {{"error", {{"status", status}, {"code", code}, {"message", message}}}};
    // Replace invalid UTF-8 (a request's text echoed back) instead of throwing.
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string default_error_code(int status) {
    switch (status) {
        case 400:
            return "bad_request";
        case 404:
            return "not_found";
        case 405:
            return "method_not_allowed";
        case 408:
            return "request_timeout";
        case 413:
            return "body_too_large";
        case 414:
            return "uri_too_long";
        case 422:
            return "over_budget";
        case 429:
            return "queue_full";
        case 431:
            return "headers_too_large";
        case 503:
            return "unavailable";
        default:
            return status >= 500 ? "internal" : "bad_request";
    }
}

std::string describe_input_error(const Error& e) {
    return e.where().field.empty() ? e.message() : e.where().field + ": " + e.message();
}

}  // namespace phasefusion::serve
