#pragma once

// Helpers for the CLI tests: run build/phasefusion as a child process, check the error line and
// that a failed command leaves nothing behind, and build malformed inputs by hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::test {

struct RunResult {
    std::vector<std::string> args;  // as passed, without the program name
    int exit_code   = -1;           // WEXITSTATUS, or -1 when the process did not exit normally
    int signal      = 0;            // the signal that ended it (a crash), 0 if it exited
    bool timed_out  = false;
    long max_rss_kb = 0;  // the child's peak resident set (wait4's ru_maxrss), for memory-bound tests
    std::string out, err;

    // "exit 2" / "killed by signal 11", then the command line and stderr, for failure messages.
    std::string describe() const;
};

// Runs PF_PHASEFUSION_EXE with these arguments (fork + execv, no shell), stdin from /dev/null,
// capturing stdout and stderr. A run longer than `timeout_s` is killed and marked timed_out.
RunResult run(const std::vector<std::string>& args, int timeout_s = 60);
// The same for another program (an example, a companion binary), by path.
RunResult run_program(const std::string& program, const std::vector<std::string>& args, int timeout_s = 60);

// The same in two steps, for tests that act on the process while it runs (e.g. send SIGINT).
// The child starts with default signal dispositions whatever this process inherited.
struct Child {
    int pid    = -1;
    int out_fd = -1, err_fd = -1;
    std::vector<std::string> args;
};
Child start(const std::vector<std::string>& args);
Child start_program(const std::string& program, const std::vector<std::string>& args);
RunResult finish(Child& child, int timeout_s = 60);

// The lines of stderr that start with "phasefusion: error: ".
std::vector<std::string> error_lines(const RunResult& r);

// Exit 2 (bad input), no crash, exactly one "phasefusion: error: " line, and that line contains
// every needle (file names, "FILE:LINE", header fields, flags).
::testing::AssertionResult is_input_error(const RunResult& r, const std::vector<std::string>& needles);

// `path` does not exist and `dir` holds exactly `expected_entries` entries (no temporaries left).
::testing::AssertionResult wrote_nothing(const std::filesystem::path& path, const std::filesystem::path& dir,
                                         size_t expected_entries = 0);

// The names in a folder, for messages.
std::string listing(const std::filesystem::path& dir);

// An .npy file with the given header dictionary body (e.g. "'descr': '<f4', 'fortran_order':
// False, 'shape': (2, 22, 3), ") and raw data bytes: format 1.0, padded as NumPy pads.
std::string npy_bytes(const std::string& dict_body, const std::string& data);

// Writes bytes to a file (plain, not atomic: test inputs only).
void write_bytes(const std::filesystem::path& path, const std::string& bytes);

// 1-based line number of byte offset `pos` in `text`.
long line_of(const std::string& text, size_t pos);

}  // namespace phasefusion::test
