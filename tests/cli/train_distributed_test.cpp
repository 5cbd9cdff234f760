// Data-parallel training (issue 21): 2 ranks with a global batch B follow the trajectory of one
// process with batch B to floating-point tolerance (train-pae and train-diffusion, started with
// --nproc 2); a rank killed with SIGKILL makes the other stop with a clear error well within
// --dist-timeout; and the checkpoint a 2-rank run left resumes in one process to the weights of an
// uninterrupted one-process run.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

// Sums over ranks reassociate float additions, and Adam turns that noise into steps of up to +-lr
// on weights whose gradient is ~0 (g / (sqrt(v) + eps)); over hundreds of steps the trajectories
// drift apart as much as one process's on 1 vs 2 threads (docs/distributed-training.md). Over the
// few dozen tiny steps here they stay close (the commit that set these says what was measured):
// each bound is about ten times that, so that another CPU's rounding passes while a missing rank,
// a wrong slice or other samples, which move weights by orders of magnitude more, do not. A wrong
// loss scale shows in the logged losses.
constexpr double kMaxPaeWeightDifference       = 6e-6;
constexpr double kMaxDiffusionWeightDifference = 1e-4;
constexpr double kMeanWeightDifference         = 1e-6;  // of the mean |weight|
constexpr double kLossTolerance                = 1e-4;  // relative

struct WeightDifference {
    double max_abs = 0, mean_abs = 0, mean_abs_weight = 0;
    int n_tensors = 0;
};

// |a - b| over the F32 tensors whose names start with `prefix` in two model files.
WeightDifference weight_difference(const fs::path& a, const fs::path& b, const std::string& prefix) {
    auto ra = io::BundleReader::open(a), rb = io::BundleReader::open(b);
    WeightDifference d;
    double sum = 0, sum_w = 0;
    long long n = 0;
    for (const auto& name : ra.names()) {
        if (name.rfind(prefix, 0) != 0) continue;
        auto va = ra.tensor(name);
        if (va.dtype != io::BundleDType::F32) continue;
        auto fa = ra.f32(name, va.shape), fb = rb.f32(name, va.shape);
        for (size_t i = 0; i < fa.size(); ++i) {
            const double e = std::fabs(static_cast<double>(fa[i]) - fb[i]);
            d.max_abs      = std::max(d.max_abs, e);
            sum += e;
            sum_w += std::fabs(fa[i]);
            ++n;
        }
        ++d.n_tensors;
    }
    d.mean_abs        = sum / static_cast<double>(std::max(1ll, n));
    d.mean_abs_weight = sum_w / static_cast<double>(std::max(1ll, n));
    std::printf("%s vs %s: max |diff| %.3g, mean |diff| %.3g, mean |w| %.3g over %d tensors\n",
                a.parent_path().filename().c_str(), b.parent_path().filename().c_str(), d.max_abs, d.mean_abs,
                d.mean_abs_weight, d.n_tensors);
    return d;
}

// The "step", "train_loss" and "val_loss" of every line of a training log.
std::vector<nlohmann::json> log_lines(const fs::path& file) {
    std::vector<nlohmann::json> lines;
    std::string text = read_file(file);
    for (size_t at = 0; at < text.size();) {
        size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        if (end > at) lines.push_back(nlohmann::json::parse(text.substr(at, end - at)));
        at = end + 1;
    }
    return lines;
}

// The two logs validate at the same steps and their losses agree to `rel`.
void expect_same_losses(const fs::path& a, const fs::path& b, double rel) {
    auto la = log_lines(a), lb = log_lines(b);
    ASSERT_EQ(la.size(), lb.size());
    for (size_t i = 0; i < la.size(); ++i) {
        EXPECT_EQ(la[i]["step"], lb[i]["step"]);
        for (const char* key : {"train_loss", "val_loss"}) {
            const double x = la[i][key].get<double>(), y = lb[i][key].get<double>();
            EXPECT_NEAR(x, y, rel * std::fabs(x)) << key << " at step " << la[i]["step"];
        }
    }
}

// tiny_config without encoder dropout, validating every 10 steps: dropout masks are drawn per rank, so only a
// model without dropout follows one process's trajectory exactly.
fs::path pae_config_without_dropout(const TempDir& dir, int steps, int checkpoint_every) {
    auto path            = tiny_config(dir, steps, checkpoint_every);
    nlohmann::json c     = nlohmann::json::parse(read_file(path));
    c["encoder_dropout"] = 0.0;
    c["validate_every"]  = 10;
    write_file_atomic(path, c.dump());
    return path;
}

std::vector<std::string> with(std::vector<std::string> args, std::initializer_list<std::string> more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

int free_port() {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family      = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n       = sizeof a;
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    ::close(fd);
    return ntohs(a.sin_port);
}

// Starts the command as rank `rank` of 2 the way torchrun would: launcher variables in the
// environment (start() forks, so the child inherits them), one thread.
Child start_rank(const std::vector<std::string>& args, int rank, int port) {
    ::setenv("RANK", std::to_string(rank).c_str(), 1);
    ::setenv("LOCAL_RANK", std::to_string(rank).c_str(), 1);
    ::setenv("WORLD_SIZE", "2", 1);
    ::setenv("MASTER_ADDR", "127.0.0.1", 1);
    ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
    Child c = start(args);
    for (const char* v : {"RANK", "LOCAL_RANK", "WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
    return c;
}

TEST(TrainDistributed, TwoPaeRanksFollowOneProcessAndAKilledRankStopsTheOther) {
    TempDir dir;
    const int steps = 40;
    auto config     = pae_config_without_dropout(dir, steps, 10);
    auto one        = run(train_args(dir / "one", config), 300);
    ASSERT_EQ(one.exit_code, 0) << one.describe();

    auto two = run(with(train_args(dir / "two", config), {"--nproc", "2"}), 300);
    ASSERT_EQ(two.exit_code, 0) << two.describe();
    EXPECT_NE(two.err.find("started 2 ranks"), std::string::npos) << two.err;
    EXPECT_NE(two.err.find("2 ranks, gradient all-reduce"), std::string::npos) << two.err;
    auto d = weight_difference(dir / "one" / "pae.pfb", dir / "two" / "pae.pfb", "pae.");
    EXPECT_GT(d.n_tensors, 4);
    EXPECT_LT(d.max_abs, kMaxPaeWeightDifference) << "2 ranks vs 1 process, " << steps << " steps";
    EXPECT_LT(d.mean_abs, kMeanWeightDifference * d.mean_abs_weight);
    expect_same_losses(dir / "one" / "train_log.jsonl", dir / "two" / "train_log.jsonl", kLossTolerance);
    // Only rank 0 writes: one log, one checkpoint, one model, nothing else.
    EXPECT_EQ(count_entries(dir / "two"), 3u) << listing(dir / "two");

    // Two ranks started as torchrun starts them; rank 1 is killed once a checkpoint is in place.
    const int port = free_port();
    auto args      = with(train_args(dir / "killed", config), {"--dist-timeout", "20"});
    Child rank0    = start_rank(args, 0, port);
    Child rank1    = start_rank(args, 1, port);
    auto deadline  = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(dir / "killed" / "checkpoint.pfb") && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(rank1.pid, SIGKILL);
    const auto killed_at = std::chrono::steady_clock::now();
    RunResult r0         = finish(rank0, 60);
    const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
    RunResult r1        = finish(rank1, 10);
    ASSERT_EQ(r1.signal, SIGKILL) << r1.describe();
    ASSERT_FALSE(fs::exists(dir / "killed" / "pae.pfb")) << "the run finished before rank 1 was killed";
    EXPECT_FALSE(r0.timed_out);
    EXPECT_EQ(r0.exit_code, 1) << r0.describe();
    auto errors = error_lines(r0);
    ASSERT_EQ(errors.size(), 1u) << r0.err;
    EXPECT_NE(errors[0].find("train-pae: rank 0 of 2: the gradient all-reduce"), std::string::npos)
        << errors[0];
    EXPECT_NE(errors[0].find("run the same command again to resume"), std::string::npos) << errors[0];
    EXPECT_LT(stop_s, 20.0) << "rank 0 did not stop within --dist-timeout";
    std::printf("rank 0 stopped %.2f s after rank 1 was killed: %s\n", stop_s, errors[0].c_str());
    auto ck = io::BundleReader::open(dir / "killed" / "checkpoint.pfb");
    int at  = nlohmann::json::parse(ck.json())["training"]["step"].get<int>();
    EXPECT_GT(at, 0);
    EXPECT_LT(at, steps);

    // The 2-rank checkpoint resumes in one process (another N) and ends where one process ends.
    auto resumed = run(train_args(dir / "killed", config), 300);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
    EXPECT_NE(resumed.err.find("resumed from " + std::to_string(at)), std::string::npos) << resumed.err;
    d = weight_difference(dir / "one" / "pae.pfb", dir / "killed" / "pae.pfb", "pae.");
    EXPECT_LT(d.max_abs, kMaxPaeWeightDifference)
        << "resumed at step " << at << " on 1 process vs uninterrupted";
    EXPECT_LT(d.mean_abs, kMeanWeightDifference * d.mean_abs_weight);
}

TEST(TrainDistributed, TwoDiffusionRanksFollowOneProcess) {
    TempDir dir;
    auto config         = tiny_diffusion_config(dir, 20);
    nlohmann::json c    = nlohmann::json::parse(read_file(config));
    c["dropout"]        = 0.0;  // dropout masks are drawn per rank
    c["batch_size"]     = 6;    // slices of 3: rank 0 holds both motion rows, rank 1 none
    c["validate_every"] = 10;
    write_file_atomic(config, c.dump());
    auto one = diffusion_model_dir(dir, "one"), two = diffusion_model_dir(dir, "two");
    auto r1 = run(train_diffusion_args(one, config), 300);
    ASSERT_EQ(r1.exit_code, 0) << r1.describe();
    auto r2 = run(with(train_diffusion_args(two, config), {"--nproc", "2"}), 300);
    ASSERT_EQ(r2.exit_code, 0) << r2.describe();
    for (const char* prefix : {"denoiser.", "text."}) {
        auto d = weight_difference(one / "diffusion.pfb", two / "diffusion.pfb", prefix);
        EXPECT_GT(d.n_tensors, 2) << prefix;
        EXPECT_LT(d.max_abs, kMaxDiffusionWeightDifference) << prefix << ": 2 ranks vs 1 process, 20 steps";
        EXPECT_LT(d.mean_abs, kMeanWeightDifference * d.mean_abs_weight) << prefix;
    }
    // The logged losses are the global batch's on both (a rank's loss scaled by its own slice
    // would show here even though Adam hides a gradient scale).
    expect_same_losses(one / "diffusion_log.jsonl", two / "diffusion_log.jsonl", kLossTolerance);
}

}  // namespace
}  // namespace phasefusion::test
