#include "train/rank_launcher.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "core/cancel.h"
#include "core/error.h"
#include "core/parse.h"
#include "core/runtime.h"

extern char** environ;

namespace phasefusion::train {

namespace {

int int_variable(const char* name, int fallback, int lo, int hi) {
    const char* v = std::getenv(name);
    if (!v || !*v) return fallback;
    return static_cast<int>(parse_int(v, Where{"", 0, name}, lo, hi));
}

// This process's arguments as the kernel holds them (main's argv after any re-exec).
std::vector<std::string> own_arguments() {
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::string> args;
    for (size_t at = 0; at < all.size();) {
        size_t end = all.find('\0', at);
        if (end == std::string::npos) end = all.size();
        args.push_back(all.substr(at, end - at));
        at = end + 1;
    }
    return args;
}

// A port nobody listens on now (the kernel's pick); rank 0 binds it a moment later.
int free_loopback_port() {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    PF_CHECK(fd >= 0, "socket: {}", std::strerror(errno));
    sockaddr_in a{};
    a.sin_family      = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port        = 0;
    socklen_t n       = sizeof a;
    const bool ok     = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0;
    ::close(fd);
    PF_CHECK(ok, "no free port on 127.0.0.1: {}", std::strerror(errno));
    return ntohs(a.sin_port);
}

std::string how_it_ended(int status) {
    if (WIFSIGNALED(status))
        return fmt::format("was killed by signal {} ({})", WTERMSIG(status), ::strsignal(WTERMSIG(status)));
    return fmt::format("exited with code {}", WEXITSTATUS(status));
}

}  // namespace

std::optional<RankEnvironment> rank_environment() {
    if (!std::getenv("WORLD_SIZE")) return std::nullopt;
    RankEnvironment e;
    e.world_size = int_variable("WORLD_SIZE", 1, 1, 65536);
    e.rank       = int_variable("RANK", 0, 0, e.world_size - 1);
    e.local_rank = int_variable("LOCAL_RANK", e.rank, 0, 65535);
    if (const char* a = std::getenv("MASTER_ADDR"); a && *a) e.master_addr = a;
    e.master_port = int_variable("MASTER_PORT", e.master_port, 1, 65535);
    return e;
}

int threads_per_local_rank(int n_ranks) {
    return std::max(1, runtime_threads() / std::max(1, n_ranks));
}

int run_local_ranks(int n_ranks, std::string_view command) {
    return run_local_ranks(n_ranks, command, [](pid_t& pid, char* const argv[], char* const envp[]) {
        return ::posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv, envp);
    });
}

int run_local_ranks(int n_ranks, std::string_view command, const RankSpawner& spawn) {
    PF_EXPECT_INPUT(n_ranks >= 1, (Where{"", 0, "--nproc"}), "must be at least 1");
    const std::vector<std::string> args = own_arguments();
    PF_CHECK(!args.empty(), "cannot read /proc/self/cmdline");
    const int port    = free_loopback_port();
    const int threads = threads_per_local_rank(n_ranks);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);

    std::vector<pid_t> pids(n_ranks, -1);
    for (int r = 0; r < n_ranks; ++r) {
        std::vector<std::string> env;
        for (char** e = environ; *e; ++e) {
            std::string_view kv(*e);
            bool ours = false;
            for (std::string_view k :
                 {"RANK=", "WORLD_SIZE=", "LOCAL_RANK=", "LOCAL_WORLD_SIZE=", "MASTER_ADDR=", "MASTER_PORT=",
                  "OMP_NUM_THREADS=", "PHASEFUSION_THREADS="})
                ours = ours || kv.substr(0, k.size()) == k;
            if (!ours) env.emplace_back(kv);
        }
        env.push_back("RANK=" + std::to_string(r));
        env.push_back("LOCAL_RANK=" + std::to_string(r));
        env.push_back("WORLD_SIZE=" + std::to_string(n_ranks));
        env.push_back("LOCAL_WORLD_SIZE=" + std::to_string(n_ranks));
        env.push_back("MASTER_ADDR=127.0.0.1");
        env.push_back("MASTER_PORT=" + std::to_string(port));
        env.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
        env.push_back("PHASEFUSION_THREADS=" + std::to_string(threads));
        std::vector<char*> envp;
        for (auto& kv : env) envp.push_back(kv.data());
        envp.push_back(nullptr);
        pid_t pid    = -1;
        const int rc = spawn(pid, argv.data(), envp.data());
        if (rc != 0) {
            // Reaped too, so that no zombie outlives the failed launch.
            for (int k = 0; k < r; ++k) ::kill(pids[k], SIGKILL);
            for (int k = 0; k < r; ++k)
                while (::waitpid(pids[k], nullptr, 0) < 0 && errno == EINTR) {
                }
            PF_CHECK(false, "could not start rank {}: {}", r, std::strerror(rc));
        }
        pids[r] = pid;
    }
    std::fprintf(stderr, "%.*s: started %d ranks on 127.0.0.1:%d, %d thread%s each\n",
                 static_cast<int>(command.size()), command.data(), n_ranks, port, threads,
                 threads == 1 ? "" : "s");

    using Clock = std::chrono::steady_clock;
    // Ranks that see a peer die stop on their own within moments (Gloo reports the closed
    // connection); a rank that hangs is only noticed at --dist-timeout, so past this grace the
    // launcher ends whatever is left.
    constexpr auto kGrace = std::chrono::seconds(5);
    int n_alive = n_ranks, first_failed = -1, first_status = 0, exit_code = 0;
    bool forwarded = false;
    Clock::time_point deadline{}, cancelled_at{};
    std::vector<int> killed;
    while (n_alive > 0) {
        int status = 0;
        pid_t pid  = ::waitpid(-1, &status, WNOHANG);
        if (pid > 0) {
            for (int r = 0; r < n_ranks; ++r) {
                if (pids[r] != pid) continue;
                pids[r] = -1;
                --n_alive;
                const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
                if (failed && first_failed < 0) {
                    first_failed = r;
                    first_status = status;
                    deadline     = Clock::now() + kGrace;
                }
            }
            continue;
        }
        // Ctrl-C reaches the ranks too (one process group) and they stop together; a signal sent to
        // this process alone is passed on after a moment (a second one would end them at once).
        if (cancel_requested() && cancelled_at == Clock::time_point{}) cancelled_at = Clock::now();
        if (cancelled_at != Clock::time_point{} && !forwarded &&
            Clock::now() > cancelled_at + std::chrono::seconds(2)) {
            for (pid_t p : pids)
                if (p > 0) ::kill(p, SIGTERM);
            forwarded = true;
        }
        if (first_failed >= 0 && Clock::now() > deadline) {
            for (int r = 0; r < n_ranks; ++r)
                if (pids[r] > 0) {
                    ::kill(pids[r], SIGKILL);
                    killed.push_back(r);
                }
            deadline = Clock::time_point::max();
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (first_failed < 0) return 0;
    if (cancel_requested()) return 130;  // each rank said "interrupted" itself
    exit_code           = WIFEXITED(first_status) ? WEXITSTATUS(first_status) : 1;
    std::string stopped = killed.empty()
                              ? "the other ranks stopped on their own"
                              : fmt::format("{} other rank{} killed after {} s", killed.size(),
                                            killed.size() == 1 ? " was" : "s were", kGrace.count());
    std::fprintf(stderr,
                 "phasefusion: error: %.*s --nproc %d: rank %d %s; %s. The last checkpoint is kept: run the "
                 "same command again to resume from it\n",
                 static_cast<int>(command.size()), command.data(), n_ranks, first_failed,
                 how_it_ended(first_status).c_str(), stopped.c_str());
    return exit_code == 0 ? 1 : exit_code;
}

}  // namespace phasefusion::train
