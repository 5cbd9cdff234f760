#pragma once

#include <string_view>

#include "core/error.h"

namespace phasefusion {

// Strict number parsing: the whole text must be a number in [lo, hi]. Errors name `where` (a flag
// or a file:line) and the allowed range. Never a bare std::stoi.
long parse_int(std::string_view text, const Where& where, long lo, long hi);
double parse_double(std::string_view text, const Where& where, double lo, double hi);

// Like parse_double but returns false instead of throwing; accepts "nan" and "inf" (the caller
// decides what to do with them).
bool try_parse_double(std::string_view text, double& out);

}  // namespace phasefusion
