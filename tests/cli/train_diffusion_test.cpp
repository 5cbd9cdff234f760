// train-diffusion and sample end to end on a tiny configuration: a run killed with SIGKILL after
// its first checkpoint and resumed ends with exactly the weights of an uninterrupted run; a changed
// config refuses to resume; sample is seeded, writes [N, 263] features and [N, 22, 3] joints, and
// refuses bad input without leaving files behind.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "io/npy.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

TEST(TrainDiffusion, KilledRunResumesToTheSameWeights) {
    TempDir dir;
    auto config = tiny_diffusion_config(dir, 200);
    auto full   = run(train_diffusion_args(diffusion_model_dir(dir, "full"), config), 300);
    ASSERT_EQ(full.exit_code, 0) << full.describe();
    ASSERT_GT(diffusion_weights(dir / "full" / "diffusion.pfb").size(), 10u);

    Child child   = start(train_diffusion_args(diffusion_model_dir(dir, "killed"), config));
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(dir / "killed" / "diffusion_checkpoint.pfb") &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(child.pid, SIGKILL);
    auto killed = finish(child, 60);
    ASSERT_EQ(killed.signal, SIGKILL) << "the run finished before it could be killed; " << killed.describe();
    ASSERT_FALSE(fs::exists(dir / "killed" / "diffusion.pfb"));
    auto ck = io::BundleReader::open(dir / "killed" / "diffusion_checkpoint.pfb");
    int at  = nlohmann::json::parse(ck.json())["training"]["step"].get<int>();
    EXPECT_GT(at, 0);
    EXPECT_LT(at, 200);
    EXPECT_TRUE(ck.has("optimizer.0.exp_avg"));

    auto resumed = run(train_diffusion_args(dir / "killed", config), 300);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
    EXPECT_NE(resumed.err.find("resumed from " + std::to_string(at)), std::string::npos) << resumed.err;
    EXPECT_EQ(diffusion_weights(dir / "full" / "diffusion.pfb"),
              diffusion_weights(dir / "killed" / "diffusion.pfb"));
    // The log has one line per validation (every 20 steps), across the kill.
    std::string log = read_file(dir / "killed" / "diffusion_log.jsonl");
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 10);
}

TEST(TrainDiffusion, ChangedConfigRefusesToResumeAndMissingPaeIsAnInputError) {
    TempDir dir;
    auto m     = diffusion_model_dir(dir, "m");
    auto first = run(train_diffusion_args(m, tiny_diffusion_config(dir, 10)), 300);
    ASSERT_EQ(first.exit_code, 0) << first.describe();
    auto again = run(train_diffusion_args(m, tiny_diffusion_config(dir, 10, 64)), 300);
    EXPECT_TRUE(is_input_error(again, {"diffusion_checkpoint.pfb", "--restart"}));
    fs::create_directories(dir / "empty");
    auto no_pae = run(train_diffusion_args(dir / "empty", dir / "tiny_diffusion.json"), 60);
    EXPECT_TRUE(is_input_error(no_pae, {"pae.pfb"}));
    auto bad_key = dir / "bad.json";
    write_file_atomic(bad_key, R"({"d_modle": 3})");
    EXPECT_TRUE(is_input_error(run(train_diffusion_args(m, bad_key), 60), {"bad.json", "d_modle"}));
}

TEST(Sample, SeededFeaturesAndJointsAndCleanFailures) {
    TempDir dir;
    auto m = diffusion_model_dir(dir, "m");
    auto t = run(train_diffusion_args(m, tiny_diffusion_config(dir, 10)), 300);
    ASSERT_EQ(t.exit_code, 0) << t.describe();
    auto sample = [&](const std::string& out, const std::string& seed, std::vector<std::string> extra = {}) {
        std::vector<std::string> a = {
            "sample", "--model", m.string(), "--text", "a person walks",     "--frames",     "30", "--steps",
            "5",      "--seed",  seed,       "--out",  (dir / out).string(), "--no-progress"};
        a.insert(a.end(), extra.begin(), extra.end());
        return run(a, 120);
    };
    auto a = sample("a.npy", "3", {"--joints", (dir / "a_joints.npy").string()});
    ASSERT_EQ(a.exit_code, 0) << a.describe();
    auto b = sample("b.npy", "3");
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    auto c = sample("c.npy", "4", {"--sampler", "ddpm", "--guidance", "1"});
    ASSERT_EQ(c.exit_code, 0) << c.describe();
    EXPECT_EQ(read_file(dir / "a.npy"), read_file(dir / "b.npy"));
    EXPECT_NE(read_file(dir / "a.npy"), read_file(dir / "c.npy"));
    auto feats = io::read_npy(dir / "a.npy");
    EXPECT_EQ(feats.shape, (std::vector<size_t>{30, 263}));
    EXPECT_EQ(io::read_npy(dir / "a_joints.npy").shape, (std::vector<size_t>{30, 22, 3}));
    auto side = nlohmann::json::parse(read_file(dir / "a.npy.json"));
    EXPECT_EQ(side["seed"].get<int>(), 3);
    EXPECT_EQ(side["text"], "a person walks");
    // The period decode used (the model's mean te - ts here), never a 0 from the model file.
    EXPECT_GE(side["period_frames"].get<double>(), 1.0);

    // A start pose: a [T, 263] clip (its last frame) works; a wrong width is refused, nothing written.
    std::string frame(263 * 4 * 2, '\0');
    write_bytes(dir / "pose.npy",
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (2, 263), ", frame));
    auto p = sample("p.npy", "1", {"--start-pose", (dir / "pose.npy").string()});
    EXPECT_EQ(p.exit_code, 0) << p.describe();
    write_bytes(dir / "bad_pose.npy",
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (5, ), ", std::string(20, '\0')));
    auto bad = sample("bad.npy", "1", {"--start-pose", (dir / "bad_pose.npy").string()});
    EXPECT_TRUE(is_input_error(bad, {"bad_pose.npy", "263"}));
    EXPECT_FALSE(fs::exists(dir / "bad.npy"));
    auto too_many = sample("x.npy", "1", {"--steps", "1000"});
    EXPECT_TRUE(is_input_error(too_many, {"--steps"}));
    EXPECT_FALSE(fs::exists(dir / "x.npy"));
    auto missing = run(
        {"sample", "--model", (dir / "nothing").string(), "--text", "x", "--out", (dir / "y.npy").string()});
    EXPECT_TRUE(is_input_error(missing, {"nothing"}));
}

}  // namespace
}  // namespace phasefusion::test
