#include "core/parse.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/float_chars.h"

namespace phasefusion {

long parse_int(std::string_view text, const Where& where, long lo, long hi) {
    long value     = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    PF_EXPECT_INPUT(ec == std::errc() && ptr == text.data() + text.size() && !text.empty(), where,
                    "'{}' is not an integer", text);
    PF_EXPECT_INPUT(value >= lo && value <= hi, where, "{} is out of range [{}, {}]", value, lo, hi);
    return value;
}

bool try_parse_double(std::string_view text, double& out) {
    // from_chars for double is in libstdc++ 12 and does not depend on the locale.
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    auto [ptr, ec] = float_from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && ptr == text.data() + text.size() && !text.empty();
}

double parse_double(std::string_view text, const Where& where, double lo, double hi) {
    double value = 0;
    PF_EXPECT_INPUT(try_parse_double(text, value) && std::isfinite(value), where,
                    "'{}' is not a finite number", text);
    PF_EXPECT_INPUT(value >= lo && value <= hi, where, "{} is out of range [{}, {}]", value, lo, hi);
    return value;
}

}  // namespace phasefusion
