#pragma once

// Shared by the libFuzzer targets: run one parser call on the input, accept phasefusion::Error of
// the kinds that bad input may cause, and crash on everything else.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "core/error.h"

namespace phasefusion::fuzz {

inline std::string_view as_text(const unsigned char* data, size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// BadInput (and Io, which none of the parsers under test should throw) is the expected answer to
// a malformed input. Internal is a failed PF_CHECK, i.e. a bug by the project's own definition
// (error.h: "a bug or an unexpected library fault"), so it crashes the run like any other
// exception would.
template <typename Fn>
int run_one(Fn&& fn) {
    try {
        fn();
    } catch (const Error& e) {
        if (e.kind() == ErrorKind::Internal) {
            std::fprintf(stderr, "phasefusion::Error of kind Internal: %s\n", e.what());
            std::abort();
        }
    }
    return 0;
}

// An invariant of the library broken on this input.
[[noreturn]] inline void fail(const char* what) {
    std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
    std::abort();
}

}  // namespace phasefusion::fuzz
