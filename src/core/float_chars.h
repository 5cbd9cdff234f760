#pragma once

#include <charconv>

namespace phasefusion {

// std::from_chars for float and double (locale-independent, no leading whitespace or '+', no "0x";
// "inf" and "nan" accepted), and std::to_chars(..., chars_format::fixed, decimals). The browser
// build's libc++ (emscripten 3.1.6, LLVM 14) lacks the floating-point overloads, so there they are
// the C library's strtod/strtof held to the same grammar and snprintf's "%.*f" (musl's: correctly
// rounded, as to_chars is); everywhere else they are std::from_chars and std::to_chars themselves.
#ifdef __EMSCRIPTEN__
std::from_chars_result float_from_chars(const char* first, const char* last, double& out);
std::from_chars_result float_from_chars(const char* first, const char* last, float& out);
std::to_chars_result fixed_to_chars(char* first, char* last, double value, int decimals);
#else
inline std::from_chars_result float_from_chars(const char* first, const char* last, double& out) {
    return std::from_chars(first, last, out);
}
inline std::from_chars_result float_from_chars(const char* first, const char* last, float& out) {
    return std::from_chars(first, last, out);
}
inline std::to_chars_result fixed_to_chars(char* first, char* last, double value, int decimals) {
    return std::to_chars(first, last, value, std::chars_format::fixed, decimals);
}
#endif

}  // namespace phasefusion
