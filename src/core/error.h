#pragma once

#include <fmt/format.h>

#include <source_location>
#include <stdexcept>
#include <string>
#include <vector>

namespace phasefusion {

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

[[noreturn]] void throw_internal(const std::source_location& loc, const std::string& message);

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
            ::phasefusion::throw_internal(std::source_location::current(),                         \
                                          ::fmt::format("check failed: " #cond ": " __VA_ARGS__)); \
    } while (0)
