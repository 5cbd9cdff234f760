#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/log.h"
#include "train/rank_launcher.h"

namespace phasefusion::cli {

// --nproc and --dist-timeout of the training commands (docs/distributed-training.md).
struct DistributedFlags {
    int nproc        = 0;
    double timeout_s = 60;

    void add_to(CLI::App& app) {
        app.add_option("--nproc", nproc,
                       "Data-parallel training on N processes of this machine (started by this command; "
                       "each gets its share of the threads). Under a launcher that sets RANK, WORLD_SIZE, "
                       "MASTER_ADDR and MASTER_PORT (torchrun) each process is one rank without it. The "
                       "config's batch size is the global batch")
            ->check(CLI::Range(1, 1024));
        app.add_option("--dist-timeout", timeout_s,
                       "Seconds after which ranks stop with an error when another rank died or hangs "
                       "(the rendezvous and every collective)")
            ->check(CLI::Range(1.0, 86400.0));
    }

    // True when this process should start the ranks itself (--nproc N > 1, no launcher variables).
    bool launches() const { return nproc > 1 && !train::rank_environment(); }

    // This process's place in a run; rank != 0 logs warnings and errors only (rank 0 speaks for all).
    std::optional<train::RankEnvironment> ranks() const {
        auto env = train::rank_environment();
        if (env && nproc > 0)
            PF_EXPECT_INPUT(env->world_size == nproc, (Where{"", 0, "--nproc"}),
                            "--nproc {} but WORLD_SIZE is {}; pass one or the other", nproc, env->world_size);
        if (env && env->rank != 0 && log::level() > log::Level::Warn) log::set_level(log::Level::Warn);
        return env;
    }
};

// "; 2 ranks, all-reduce 1.2 MB per step in 1 bucket, 3.4 s of 56 s" for a training summary line.
template <typename Summary>
std::string distributed_summary(const Summary& s) {
    if (s.world_size <= 1) return "";
    return fmt::format(
        "; {} ranks, gradient all-reduce {:.2f} MB per step in {} bucket{}, {:.1f} s of {:.0f} s",
        s.world_size, s.allreduce_bytes_per_step / 1e6, s.allreduce_buckets,
        s.allreduce_buckets == 1 ? "" : "s", s.allreduce_seconds, s.seconds);
}

}  // namespace phasefusion::cli
