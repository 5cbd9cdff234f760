#include "core/float_chars.h"

#ifdef __EMSCRIPTEN__
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <system_error>

namespace phasefusion {
namespace {

// What from_chars rejects and strtod would take: leading whitespace, a '+', a hex prefix.
bool from_chars_start(const char* first, const char* last) {
    const char* p = first;
    if (p != last && *p == '-') ++p;
    if (p == last || std::isspace(static_cast<unsigned char>(*p)) || *p == '+' || *p == '-') return false;
    return !(p + 1 < last && p[0] == '0' && (p[1] == 'x' || p[1] == 'X'));
}

template <class T, class Fn>
std::from_chars_result parse(const char* first, const char* last, T& out, Fn strto) {
    if (!from_chars_start(first, last)) return {first, std::errc::invalid_argument};
    // strtod needs a terminated string; musl's ignores the locale's decimal point.
    const std::string text(first, last);
    char* end = nullptr;
    errno     = 0;
    const T v = strto(text.c_str(), &end);
    if (end == text.c_str()) return {first, std::errc::invalid_argument};
    const char* ptr = first + (end - text.c_str());
    if (errno == ERANGE) return {ptr, std::errc::result_out_of_range};
    out = v;
    return {ptr, std::errc()};
}

}  // namespace

std::from_chars_result float_from_chars(const char* first, const char* last, double& out) {
    return parse(first, last, out, [](const char* s, char** e) { return std::strtod(s, e); });
}
std::from_chars_result float_from_chars(const char* first, const char* last, float& out) {
    return parse(first, last, out, [](const char* s, char** e) { return std::strtof(s, e); });
}

std::to_chars_result fixed_to_chars(char* first, char* last, double value, int decimals) {
    const auto room = static_cast<size_t>(last - first);
    const int n     = std::snprintf(first, room, "%.*f", decimals, value);
    // snprintf writes a terminating NUL that to_chars does not: the text must fit with one byte spare.
    if (n < 0 || static_cast<size_t>(n) >= room) return {last, std::errc::value_too_large};
    return {first + n, std::errc()};
}

}  // namespace phasefusion
#endif
