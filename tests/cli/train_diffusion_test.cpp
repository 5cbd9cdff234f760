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

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

// 7 walks and 2 runs imported, and a tiny PAE trained on them, once per test binary.
struct Fixture {
    TempDir dir;
    fs::path dataset, pae;

    Fixture() {
        std::string tsv = "path\tcontent\tstyle\ttake\n";
        for (const char* n :
             {"walk_normal_002", "walk_normal_006", "walk_normal_009", "walk_normal_013", "walk_normal_016",
              "walk_normal_019", "walk_normal_023", "run_normal_004", "run_normal_012"})
            tsv += std::string("data/dataset-2_") + n + ".bvh\twalk\tnormal\t" + n + "\n";
        write_file_atomic(dir / "labels.tsv", tsv);
        auto r = run({"import", "--bvh", shared_path("data/bandai/dataset-2").string(), "--labels",
                      (dir / "labels.tsv").string(), "--out", (dir / "ds").string(), "--no-progress"});
        EXPECT_EQ(r.exit_code, 0) << r.describe();
        nlohmann::json c = {{"n_phases", 8},        {"encoder_hidden", 32},   {"encoder_channels", 4},
                            {"encoder_frames", 16}, {"decoder_channels", 16}, {"window_frames", 32},
                            {"window_stride", 16},  {"batch_size", 4},        {"steps", 20},
                            {"threads", 1}};
        write_file_atomic(dir / "pae.json", c.dump());
        auto t = run({"train-pae", "--data", (dir / "ds").string(), "--out", (dir / "pae").string(),
                      "--config", (dir / "pae.json").string(), "--no-progress"},
                     300);
        EXPECT_EQ(t.exit_code, 0) << t.describe();
        dataset = dir / "ds";
        pae     = dir / "pae" / "pae.pfb";
    }
};

const Fixture& fixture() {
    static Fixture f;
    return f;
}

fs::path model_dir(const TempDir& dir, const std::string& name) {
    fs::create_directories(dir / name);
    fs::copy_file(fixture().pae, dir / name / "pae.pfb", fs::copy_options::overwrite_existing);
    return dir / name;
}

fs::path tiny_config(const TempDir& dir, int steps, int d_model = 32) {
    nlohmann::json c = {
        {"d_model", d_model},     {"n_layers", 1},          {"n_heads", 2},         {"ff_dim", 64},
        {"text_dim", 16},         {"text_layers", 1},       {"text_heads", 2},      {"text_ff_dim", 32},
        {"diffusion_steps", 100}, {"batch_size", 4},        {"motion_rows", 2},     {"steps", steps},
        {"warmup_steps", 5},      {"checkpoint_every", 10}, {"validate_every", 20}, {"threads", 1}};
    write_file_atomic(dir / "tiny.json", c.dump());
    return dir / "tiny.json";
}

std::vector<std::string> train_args(const fs::path& model, const fs::path& config) {
    return {"train-diffusion", "--data",       fixture().dataset.string(),
            "--model",         model.string(), "--config",
            config.string(),   "--no-progress"};
}

// Every weight tensor of a model file (denoiser.*, text.*), bytes.
std::map<std::string, std::string> weights(const fs::path& file) {
    auto r = io::BundleReader::open(file);
    std::map<std::string, std::string> out;
    for (const auto& n : r.names()) {
        if (n.rfind("denoiser.", 0) != 0 && n.rfind("text.", 0) != 0) continue;
        auto v = r.tensor(n);
        out[n] = std::string(reinterpret_cast<const char*>(v.data.data()), v.data.size());
    }
    return out;
}

TEST(TrainDiffusion, KilledRunResumesToTheSameWeights) {
    TempDir dir;
    auto config = tiny_config(dir, 200);
    auto full   = run(train_args(model_dir(dir, "full"), config), 300);
    ASSERT_EQ(full.exit_code, 0) << full.describe();
    ASSERT_GT(weights(dir / "full" / "diffusion.pfb").size(), 10u);

    Child child   = start(train_args(model_dir(dir, "killed"), config));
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

    auto resumed = run(train_args(dir / "killed", config), 300);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
    EXPECT_NE(resumed.err.find("resumed from " + std::to_string(at)), std::string::npos) << resumed.err;
    EXPECT_EQ(weights(dir / "full" / "diffusion.pfb"), weights(dir / "killed" / "diffusion.pfb"));
    // The log has one line per validation (every 20 steps), across the kill.
    std::string log = read_file(dir / "killed" / "diffusion_log.jsonl");
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 10);
}

TEST(TrainDiffusion, ChangedConfigRefusesToResumeAndMissingPaeIsAnInputError) {
    TempDir dir;
    auto m     = model_dir(dir, "m");
    auto first = run(train_args(m, tiny_config(dir, 10)), 300);
    ASSERT_EQ(first.exit_code, 0) << first.describe();
    auto again = run(train_args(m, tiny_config(dir, 10, 64)), 300);
    EXPECT_TRUE(is_input_error(again, {"diffusion_checkpoint.pfb", "--restart"}));
    fs::create_directories(dir / "empty");
    auto no_pae = run(train_args(dir / "empty", dir / "tiny.json"), 60);
    EXPECT_TRUE(is_input_error(no_pae, {"pae.pfb"}));
    auto bad_key = dir / "bad.json";
    write_file_atomic(bad_key, R"({"d_modle": 3})");
    EXPECT_TRUE(is_input_error(run(train_args(m, bad_key), 60), {"bad.json", "d_modle"}));
}

TEST(Sample, SeededFeaturesAndJointsAndCleanFailures) {
    TempDir dir;
    auto m = model_dir(dir, "m");
    auto t = run(train_args(m, tiny_config(dir, 10)), 300);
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
