#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>
#include <version>

// libstdc++ 12 defines std::source_location only when the compiler has __builtin_source_location
// (g++ 11+, clang 15+); Debian 12's clang 14, which builds the fuzzers, lacks it. SourceLocation
// is the standard type where it exists and a stand-in with the same interface, built from the
// older __builtin_FILE/LINE builtins that every supported compiler has, where it does not.
#if defined(__cpp_lib_source_location)
#include <source_location>
#endif

namespace phasefusion {

#if defined(__cpp_lib_source_location)
using SourceLocation = std::source_location;
#else
class SourceLocation {
  public:
    static constexpr SourceLocation current(const char* file           = __builtin_FILE(),
                                            const char* function       = __builtin_FUNCTION(),
                                            std::uint_least32_t line   = __builtin_LINE(),
                                            std::uint_least32_t column = __builtin_COLUMN()) noexcept {
        SourceLocation loc;
        loc.file_     = file;
        loc.function_ = function;
        loc.line_     = line;
        loc.column_   = column;
        return loc;
    }
    constexpr SourceLocation() noexcept = default;
    constexpr std::uint_least32_t line() const noexcept { return line_; }
    constexpr std::uint_least32_t column() const noexcept { return column_; }
    constexpr const char* file_name() const noexcept { return file_; }
    constexpr const char* function_name() const noexcept { return function_; }

  private:
    const char* file_           = "";
    const char* function_       = "";
    std::uint_least32_t line_   = 0;
    std::uint_least32_t column_ = 0;
};
#endif

// Where a problem lies, in the user's terms: an input file with a line (1-based, 0 = unknown) and
// optionally a named field (a JSON key, a BVH channel, an npy header key, a bundle entry).
struct Where {
    std::string file;
    long line = 0;
    std::string field;

    std::string to_string() const;
};

enum class ErrorKind {
    BadInput,   // the user's data or flags are wrong: exit 2
    Io,         // the file system refused: exit 2 (the user can fix it)
    Internal,   // a bug or an unexpected library fault: exit 1
    Cancelled,  // SIGINT: exit 130
};

// The one exception type of the project. Its message says what is wrong and what to do; context
// lines are added as it propagates ("importing dataset-2_walk_normal_002.bvh").
class Error : public std::exception {
  public:
    Error(ErrorKind kind, Where where, std::string message);

    ErrorKind kind() const { return kind_; }
    const Where& where() const { return where_; }
    const std::string& message() const { return message_; }
    const std::vector<std::string>& context() const { return context_; }

    Error& add_context(std::string context);
    // Library code that works on arrays does not know their file; front ends fill it in.
    Error& set_file_if_empty(std::string file);
    // "FILE:LINE: field: message (while context)".
    const char* what() const noexcept override { return what_.c_str(); }

  private:
    void rebuild();

    ErrorKind kind_;
    Where where_;
    std::string message_;
    std::vector<std::string> context_;
    std::string what_;
};

[[noreturn]] void throw_internal(const SourceLocation& loc, const std::string& message);

}  // namespace phasefusion

// User-input errors carry the input's location; internal faults carry the source's.
#define PF_EXPECT_INPUT(cond, where, ...)                                           \
    do {                                                                            \
        if (!(cond))                                                                \
            throw ::phasefusion::Error(::phasefusion::ErrorKind::BadInput, (where), \
                                       ::fmt::format(__VA_ARGS__));                 \
    } while (0)

#define PF_FAIL_INPUT(where, ...) \
    throw ::phasefusion::Error(::phasefusion::ErrorKind::BadInput, (where), ::fmt::format(__VA_ARGS__))

#define PF_CHECK(cond, ...)                                                                        \
    do {                                                                                           \
        if (!(cond))                                                                               \
            ::phasefusion::throw_internal(::phasefusion::SourceLocation::current(),                \
                                          ::fmt::format("check failed: " #cond ": " __VA_ARGS__)); \
    } while (0)
