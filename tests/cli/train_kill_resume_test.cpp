// Crash safety of training (issue 6): train-pae and train-diffusion killed with SIGKILL at
// pseudo-random moments,
// some of them inside a checkpoint write, and started again each time. After every kill the
// checkpoint is whole (it opens with its checksums) and never older than the one before; every
// restart resumes from it, never from step 0; and the run that finally completes has exactly the
// weights of a run that was never interrupted.
//
// The moments come from a seeded generator, so the schedule is the same on every run; where in
// the trainer's work a timed kill lands still depends on the machine's speed, which is the point.
// Kills at checkpoint writes are tied to file system events (inotify), not to timing: the process
// dies right after it created the temporary checkpoint file, or right after it renamed it.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <thread>

#include "cli_run.h"
#include "io/bundle_file.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

// When to kill: `delay_ms` after the start, or at the n-th (0-based, counted from the start of
// this run) creation of a temporary checkpoint file, or at the n-th rename onto checkpoint.pfb.
struct KillMoment {
    enum class Kind { AfterDelay, AtCheckpointCreate, AtCheckpointRename } kind;
    int value;

    std::string describe() const {
        switch (kind) {
            case Kind::AfterDelay:
                return "after " + std::to_string(value) + " ms";
            case Kind::AtCheckpointCreate:
                return "at the creation of temporary checkpoint #" + std::to_string(value);
            case Kind::AtCheckpointRename:
                return "at the rename of checkpoint #" + std::to_string(value);
        }
        return "";
    }
};

// Seeded: the same schedule every run. The first two moments fall before or around the first
// checkpoint (a kill with nothing or one checkpoint on disk).
std::vector<KillMoment> kill_schedule(uint32_t seed, int n_moments, int max_delay_ms) {
    std::mt19937 rng(seed);
    std::vector<KillMoment> moments = {{KillMoment::Kind::AfterDelay, 200 + static_cast<int>(rng() % 300)},
                                       {KillMoment::Kind::AtCheckpointCreate, 0}};
    while (static_cast<int>(moments.size()) < n_moments) {
        switch (rng() % 3) {
            case 0:
                moments.push_back({KillMoment::Kind::AfterDelay,
                                   300 + static_cast<int>(rng() % std::max(1, max_delay_ms))});
                break;
            case 1:
                moments.push_back({KillMoment::Kind::AtCheckpointCreate, static_cast<int>(rng() % 3)});
                break;
            default:
                moments.push_back({KillMoment::Kind::AtCheckpointRename, static_cast<int>(rng() % 3)});
                break;
        }
    }
    return moments;
}

// Watches a model folder for the writes of one checkpoint file.
class CheckpointWatch {
  public:
    CheckpointWatch(const fs::path& dir, std::string checkpoint) : checkpoint_(std::move(checkpoint)) {
        fd_ = ::inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
        EXPECT_GE(fd_, 0) << "inotify_init1";
        EXPECT_GE(::inotify_add_watch(fd_, dir.c_str(), IN_CREATE | IN_MOVED_TO), 0) << "inotify_add_watch";
    }
    ~CheckpointWatch() {
        if (fd_ >= 0) ::close(fd_);
    }
    CheckpointWatch(const CheckpointWatch&)            = delete;
    CheckpointWatch& operator=(const CheckpointWatch&) = delete;

    // Waits for the `n`-th event of the kind (0-based); false when the deadline passed or the
    // child `pid` ended first (checked without reaping it, so finish() still sees its status).
    bool wait_for(KillMoment::Kind kind, int n, int pid, std::chrono::steady_clock::time_point deadline) {
        int seen = 0;
        alignas(inotify_event) char buf[4096];
        while (std::chrono::steady_clock::now() < deadline) {
            siginfo_t info{};
            if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
                info.si_pid == pid)
                return false;
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 5) <= 0) continue;
            ssize_t got = ::read(fd_, buf, sizeof buf);
            for (ssize_t at = 0; at < got;) {
                auto* e = reinterpret_cast<inotify_event*>(buf + at);
                at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
                std::string name = e->len > 0 ? e->name : "";
                bool match       = kind == KillMoment::Kind::AtCheckpointCreate
                                       ? (e->mask & IN_CREATE) && name.rfind("." + checkpoint_ + ".tmp", 0) == 0
                                       : (e->mask & IN_MOVED_TO) && name == checkpoint_;
                if (match && seen++ == n) return true;
            }
        }
        return false;
    }

  private:
    std::string checkpoint_;
    int fd_ = -1;
};

// The step the checkpoint holds; fails the test when the file does not open (framing, header or
// checksum broken).
std::optional<int> checkpoint_step(const fs::path& file) {
    if (!fs::exists(file)) return std::nullopt;
    try {
        auto r = io::BundleReader::open(file);
        return nlohmann::json::parse(r.json())["training"]["step"].get<int>();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "the checkpoint left by a kill does not load: " << e.what();
        return -1;
    }
}

// "resuming from step N" in a run's log, if it got that far.
std::optional<int> resumed_from(const std::string& err) {
    std::smatch m;
    if (std::regex_search(err, m, std::regex("resuming from step ([0-9]+)"))) return std::stoi(m[1]);
    return std::nullopt;
}

// One training command under test: its command line for a model folder, the files it writes
// there, and how to read the weights that must match bit for bit.
struct Training {
    std::function<std::vector<std::string>(const fs::path& out)> args;
    std::string checkpoint, model;
    std::function<std::map<std::string, std::string>(const fs::path& file)> weights;
    int steps, checkpoint_every;
};

// `full` and `out` are model folders ready for the command (empty, or holding what it needs).
void survives_kills_at_random_moments(const Training& t, const fs::path& full, const fs::path& out,
                                      uint32_t seed) {
    auto t0       = std::chrono::steady_clock::now();
    auto full_run = run(t.args(full), 300);
    ASSERT_EQ(full_run.exit_code, 0) << full_run.describe();
    const int full_ms = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());

    std::optional<int> last;  // the checkpoint's step after the previous kill
    int n_kills = 0, n_with_checkpoint = 0;
    for (const KillMoment& moment : kill_schedule(seed, 8, full_ms / 2)) {
        SCOPED_TRACE("kill " + moment.describe());
        CheckpointWatch watch(out, t.checkpoint);
        Child child   = start(t.args(out));
        auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
        if (moment.kind == KillMoment::Kind::AfterDelay)
            std::this_thread::sleep_for(std::chrono::milliseconds(moment.value));
        else
            watch.wait_for(moment.kind, moment.value, child.pid, deadline);
        ::kill(child.pid, SIGKILL);  // a finished child is a zombie until finish() reaps it
        RunResult r = finish(child, 120);
        if (r.signal != SIGKILL) {
            // The run completed before the moment came: nothing more to interrupt. Its final
            // checkpoint is the one the last run must resume from.
            ASSERT_EQ(r.exit_code, 0) << r.describe();
            last = checkpoint_step(out / t.checkpoint);
            break;
        }
        ++n_kills;
        if (auto from = resumed_from(r.err)) {
            ASSERT_TRUE(last.has_value()) << "resumed without a checkpoint: " << r.err;
            EXPECT_EQ(*from, *last) << r.err;
        }
        EXPECT_FALSE(fs::exists(out / t.model) && !fs::exists(out / t.checkpoint));
        std::optional<int> now = checkpoint_step(out / t.checkpoint);
        if (last) {
            ASSERT_TRUE(now.has_value()) << "a kill removed the checkpoint";
            EXPECT_GE(*now, *last) << "the checkpoint went back in time";
        }
        if (now) {
            EXPECT_GT(*now, 0);
            EXPECT_LE(*now, t.steps);
            EXPECT_EQ(*now % t.checkpoint_every == 0 || *now == t.steps, true) << *now;
            ++n_with_checkpoint;
        }
        std::printf(
            "kill %s: checkpoint at step %s%s\n", moment.describe().c_str(),
            now ? std::to_string(*now).c_str() : "(none yet)",
            resumed_from(r.err) ? (", resumed from " + std::to_string(*resumed_from(r.err))).c_str() : "");
        last = now;
    }
    // The schedule must have interrupted the run, and most kills must have found a checkpoint.
    EXPECT_GE(n_kills, 4);
    EXPECT_GE(n_with_checkpoint, 3);

    auto rest = run(t.args(out), 300);
    ASSERT_EQ(rest.exit_code, 0) << rest.describe();
    if (last) {
        EXPECT_EQ(resumed_from(rest.err), last) << rest.err;
        EXPECT_NE(rest.err.find("resumed from " + std::to_string(*last)), std::string::npos) << rest.err;
    }
    EXPECT_EQ(t.weights(full / t.model), t.weights(out / t.model));
    EXPECT_EQ(checkpoint_step(out / t.checkpoint), t.steps);
    // Temporaries of writes that a kill interrupted are cleared by the next run.
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(TrainKillResume, TrainPaeSurvivesKillsAtRandomMomentsWithExactWeights) {
    TempDir dir;
    const fs::path config = tiny_config(dir, 200, 10);
    Training t{[&](const fs::path& out) { return train_args(out, config); },
               "checkpoint.pfb",
               "pae.pfb",
               weights,
               200,
               10};
    fs::create_directories(dir / "killed");
    survives_kills_at_random_moments(t, dir / "full", dir / "killed", 20261214u);
}

TEST(TrainKillResume, TrainDiffusionSurvivesKillsAtRandomMomentsWithExactWeights) {
    TempDir dir;
    const fs::path config = tiny_diffusion_config(dir, 200, 32, 10);
    Training t{[&](const fs::path& out) { return train_diffusion_args(out, config); },
               "diffusion_checkpoint.pfb",
               "diffusion.pfb",
               diffusion_weights,
               200,
               10};
    survives_kills_at_random_moments(t, diffusion_model_dir(dir, "full"), diffusion_model_dir(dir, "killed"),
                                     20261215u);
}

}  // namespace
}  // namespace phasefusion::test
