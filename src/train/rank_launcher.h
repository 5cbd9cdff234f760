#pragma once

// The torch-free half of data-parallel training: where this process stands in a run (the launcher
// variables torchrun sets) and `--nproc N` on one machine, which starts the N ranks itself.
#include <sys/types.h>

#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace phasefusion::train {

// Where this process stands in a data-parallel run.
struct RankEnvironment {
    int rank = 0, world_size = 1, local_rank = 0;
    std::string master_addr = "127.0.0.1";  // the host of rank 0, which serves the rendezvous store
    int master_port         = 29500;
};

// RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT as torchrun sets them; nullopt when
// WORLD_SIZE is unset (one process, no group). A malformed value is an input error naming the
// variable.
std::optional<RankEnvironment> rank_environment();

// `--nproc N` on one machine: starts N copies of this process (/proc/self/exe with the same
// arguments) as ranks 0..N-1 (MASTER_ADDR 127.0.0.1, a free port, each with its share of this
// process's threads), waits for all of them and returns the exit code the command should return.
// When one rank fails (an exit code other than 0, or a signal) the others get a few seconds to stop
// on their own, with their own errors, and are killed after that; the message names the rank and
// how it ended. SIGINT or SIGTERM to this process is passed on to the ranks.
int run_local_ranks(int n_ranks, std::string_view command);

// How run_local_ranks starts a rank: posix_spawn's contract (0 and the pid, or an errno). Tests
// give one that fails, to check that a failed launch leaves no rank running or unreaped.
using RankSpawner = std::function<int(pid_t& pid, char* const argv[], char* const envp[])>;
int run_local_ranks(int n_ranks, std::string_view command, const RankSpawner& spawn);

// This process's threads split over `n_ranks` (at least 1 each).
int threads_per_local_rank(int n_ranks);

}  // namespace phasefusion::train
