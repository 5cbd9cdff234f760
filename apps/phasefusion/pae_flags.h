#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/atomic_file.h"
#include "phase/pae_config.h"

namespace phasefusion::cli {

// Options shared by train-pae and ablate-pae: a config file plus the flags that override it.
struct PAEFlags {
    std::string config_file;
    int steps = 0, batch = 0, seed = -1, threads = 0;
    double minutes = -1, lr = 0;

    void add_to(CLI::App& app) {
        app.add_option("--config", config_file,
                       "PAE config JSON (see docs/pae.md); flags override its fields");
        app.add_option("--steps", steps, "Training steps (cosine schedule length)")
            ->check(CLI::Range(1, 100000000));
        app.add_option("--minutes", minutes, "Stop after this much training time (0: no limit)")
            ->check(CLI::Range(0.0, 1e6));
        app.add_option("--batch", batch, "Batch size")->check(CLI::Range(1, 4096));
        app.add_option("--lr", lr, "Peak learning rate")->check(CLI::Range(1e-8, 1.0));
        app.add_option("--seed", seed, "Random seed")->check(CLI::Range(0, 1 << 30));
        app.add_option("--threads", threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    }
    phase::PAEConfig resolve() const {
        phase::PAEConfig c;
        if (!config_file.empty()) c = phase::PAEConfig::from_json(read_file(config_file), config_file);
        if (steps > 0) c.steps = steps;
        if (minutes >= 0) c.time_budget_s = minutes * 60;
        if (batch > 0) c.batch_size = batch;
        if (lr > 0) c.lr_max = lr;
        if (seed >= 0) c.seed = seed;
        if (threads > 0) c.threads = threads;
        c.validate();
        return c;
    }
};

}  // namespace phasefusion::cli
