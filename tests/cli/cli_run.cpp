#include "cli_run.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

#include "support/temp_dir.h"

#ifndef PF_PHASEFUSION_EXE
#error "PF_PHASEFUSION_EXE must name the phasefusion binary (set in tests/cli/CMakeLists.txt)"
#endif

namespace phasefusion::test {
namespace fs = std::filesystem;

std::string RunResult::describe() const {
    std::ostringstream s;
    if (timed_out) s << "timed out, ";
    if (signal != 0)
        s << "killed by signal " << signal << " (" << strsignal(signal) << ")";
    else
        s << "exit " << exit_code;
    s << "\n  command: phasefusion";
    for (const auto& a : args) s << " '" << a << "'";
    s << "\n  stderr: " << (err.empty() ? "(empty)" : err)
      << "\n  stdout: " << (out.empty() ? "(empty)" : out);
    return s.str();
}

Child start(const std::vector<std::string>& args) {
    return start_program(PF_PHASEFUSION_EXE, args);
}

Child start_program(const std::string& program, const std::vector<std::string>& args) {
    Child c;
    c.args = args;
    // Everything the child needs is built before fork: only async-signal-safe calls after it.
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const auto& a : c.args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);

    int out_pipe[2], err_pipe[2];
    if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) {
        ADD_FAILURE() << "pipe2: " << std::strerror(errno);
        return c;
    }
    pid_t pid = ::fork();
    if (pid < 0) {
        ADD_FAILURE() << "fork: " << std::strerror(errno);
        return c;
    }
    if (pid == 0) {
        // A test runner started in the background may pass SIGINT ignored: reset what we rely on.
        struct sigaction dfl {};
        dfl.sa_handler = SIG_DFL;
        for (int sig : {SIGINT, SIGTERM, SIGPIPE}) ::sigaction(sig, &dfl, nullptr);
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, 0);
        ::dup2(out_pipe[1], 1);
        ::dup2(err_pipe[1], 2);
        ::execv(program.c_str(), argv.data());
        const char msg[]        = "cli test: execv of the program failed\n";
        [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
        ::_exit(127);
    }
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    c.pid    = pid;
    c.out_fd = out_pipe[0];
    c.err_fd = err_pipe[0];
    return c;
}

RunResult finish(Child& c, int timeout_s) {
    RunResult r;
    r.args = c.args;
    if (c.pid < 0) return r;
    const auto deadline   = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    pollfd fds[2]         = {{c.out_fd, POLLIN, 0}, {c.err_fd, POLLIN, 0}};
    std::string* sinks[2] = {&r.out, &r.err};
    int open_fds          = 2;
    char buf[65536];
    while (open_fds > 0) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                                          std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            r.timed_out = true;
            ::kill(c.pid, SIGKILL);
            break;
        }
        int n = ::poll(fds, 2, static_cast<int>(left.count()));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) break;
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || fds[i].revents == 0) continue;
            ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
            if (got > 0) {
                sinks[i]->append(buf, static_cast<size_t>(got));
            } else if (got == 0 || errno != EINTR) {
                ::close(fds[i].fd);
                fds[i].fd = -1;
                --open_fds;
            }
        }
    }
    for (auto& f : fds)
        if (f.fd >= 0) ::close(f.fd);
    int status = 0;
    rusage usage{};
    while (::wait4(c.pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    c.pid        = -1;
    r.max_rss_kb = usage.ru_maxrss;
    if (WIFEXITED(status))
        r.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
        r.signal = WTERMSIG(status);
    return r;
}

RunResult run(const std::vector<std::string>& args, int timeout_s) {
    Child c = start(args);
    return finish(c, timeout_s);
}

RunResult run_program(const std::string& program, const std::vector<std::string>& args, int timeout_s) {
    Child c = start_program(program, args);
    return finish(c, timeout_s);
}

std::vector<std::string> error_lines(const RunResult& r) {
    std::vector<std::string> lines;
    std::istringstream in(r.err);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("phasefusion: error: ", 0) == 0) lines.push_back(line);
    return lines;
}

::testing::AssertionResult is_input_error(const RunResult& r, const std::vector<std::string>& needles) {
    if (r.signal != 0 || r.timed_out)
        return ::testing::AssertionFailure() << "crashed or hung: " << r.describe();
    if (r.exit_code != 2)
        return ::testing::AssertionFailure() << "expected exit 2 (bad input): " << r.describe();
    auto lines = error_lines(r);
    if (lines.size() != 1)
        return ::testing::AssertionFailure() << "expected exactly one 'phasefusion: error: ' line, got "
                                             << lines.size() << ": " << r.describe();
    for (const auto& n : needles)
        if (lines[0].find(n) == std::string::npos)
            return ::testing::AssertionFailure() << "the error line does not name '" << n
                                                 << "'\n  line: " << lines[0] << "\n  " << r.describe();
    return ::testing::AssertionSuccess();
}

std::string listing(const fs::path& dir) {
    std::string out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) out += " " + e.path().filename().string();
    return out.empty() ? " (empty)" : out;
}

::testing::AssertionResult wrote_nothing(const fs::path& path, const fs::path& dir, size_t expected_entries) {
    if (fs::exists(path))
        return ::testing::AssertionFailure() << "the output " << path << " exists after a failure";
    size_t n = count_entries(dir);
    if (n != expected_entries)
        return ::testing::AssertionFailure()
               << dir << " holds " << n << " entries, expected " << expected_entries
               << " (a temporary left behind?):" << listing(dir);
    return ::testing::AssertionSuccess();
}

std::string npy_bytes(const std::string& dict_body, const std::string& data) {
    std::string header = "{" + dict_body + "}";
    size_t total       = 10 + header.size() + 1;  // magic 6, version 2, length 2, then the '\n'
    header += std::string((64 - total % 64) % 64, ' ') + "\n";
    std::string out = std::string("\x93") + "NUMPY";
    out += '\x01';
    out += '\x00';
    out += static_cast<char>(header.size() & 0xff);
    out += static_cast<char>((header.size() >> 8) & 0xff);
    return out + header + data;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f) ADD_FAILURE() << "cannot write test input " << path;
}

long line_of(const std::string& text, size_t pos) {
    return 1 + static_cast<long>(std::count(
                   text.begin(), text.begin() + static_cast<long>(std::min(pos, text.size())), '\n'));
}

}  // namespace phasefusion::test
