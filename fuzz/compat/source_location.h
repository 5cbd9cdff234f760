#pragma once

// Forced into every translation unit of the fuzz build (-include) when the standard library has
// no std::source_location for this compiler: libstdc++ 12 defines it only when the compiler has
// __builtin_source_location, which clang gained in version 15, so clang 14 (Debian 12) cannot
// compile core/error.h. This stand-in has the same interface, built from the older builtins.

#include <version>

#if !defined(__cpp_lib_source_location)
#include <cstdint>
#include <source_location>  // empty here; included so that later includes of it are no-ops

namespace std {
struct source_location {
    static constexpr source_location current(const char* file      = __builtin_FILE(),
                                             const char* function  = __builtin_FUNCTION(),
                                             uint_least32_t line   = __builtin_LINE(),
                                             uint_least32_t column = __builtin_COLUMN()) noexcept {
        source_location loc;
        loc.file_     = file;
        loc.function_ = function;
        loc.line_     = line;
        loc.column_   = column;
        return loc;
    }
    constexpr source_location() noexcept = default;
    constexpr uint_least32_t line() const noexcept { return line_; }
    constexpr uint_least32_t column() const noexcept { return column_; }
    constexpr const char* file_name() const noexcept { return file_; }
    constexpr const char* function_name() const noexcept { return function_; }

  private:
    const char* file_      = "";
    const char* function_  = "";
    uint_least32_t line_   = 0;
    uint_least32_t column_ = 0;
};
}  // namespace std
#endif
