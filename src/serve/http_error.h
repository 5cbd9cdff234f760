#pragma once

#include <string>

#include "core/error.h"

namespace phasefusion::serve {

// The body of every error answer (docs/serve.md):
//   {"error": {"status": 400, "code": "bad_request", "message": "prompts[0].seconds: ..."}}
std::string error_body(int status, const std::string& code, const std::string& message);
// The code of a status the server answers without a handler's body (404 from routing, 413 from
// the body limit, ...).
std::string default_error_code(int status);
// "field: message" for a user's error; the message alone without a field.
std::string describe_input_error(const Error& e);

}  // namespace phasefusion::serve
