#include "train/rank_launcher.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>

#include "core/error.h"

namespace phasefusion::train {
namespace {

// Issue 28: when a rank could not be started, the ones already started were killed but never
// reaped (zombies until the launcher exited).
TEST(RankLauncher, AFailedSpawnKillsAndReapsTheRanksAlreadyStarted) {
    std::vector<pid_t> started;
    auto spawn = [&](pid_t& pid, char* const[], char* const envp[]) {
        if (started.size() == 2) return EAGAIN;  // the third rank cannot start
        char sleep_path[] = "/bin/sleep", seconds[] = "60";
        char* const argv[] = {sleep_path, seconds, nullptr};
        const int rc       = ::posix_spawn(&pid, sleep_path, nullptr, nullptr, argv, envp);
        if (rc == 0) started.push_back(pid);
        return rc;
    };
    try {
        run_local_ranks(3, "test", spawn);
        FAIL() << "a rank that cannot start must be an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("could not start rank 2"), std::string::npos) << e.what();
    }
    ASSERT_EQ(started.size(), 2u);
    for (pid_t pid : started) {
        // Reaped already: not ours to wait for any more (a zombie would be reaped here, a
        // running rank would answer 0).
        errno = 0;
        EXPECT_EQ(::waitpid(pid, nullptr, WNOHANG), -1) << "rank pid " << pid << " was left unreaped";
        EXPECT_EQ(errno, ECHILD);
        if (::kill(pid, 0) == 0) ::kill(pid, SIGKILL);
    }
}

}  // namespace
}  // namespace phasefusion::train
