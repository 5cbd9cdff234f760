// train-pae end to end on a tiny configuration: a run killed with SIGKILL after a checkpoint and
// resumed ends with exactly the weights of an uninterrupted run; recon writes the contract JSON.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

TEST(TrainPae, KilledRunResumesToTheSameWeights) {
    TempDir dir;
    auto config = tiny_config(dir, 300);
    auto full   = run(train_args(dir / "full", config), 300);
    ASSERT_EQ(full.exit_code, 0) << full.describe();

    Child child = start(train_args(dir / "killed", config));
    // Kill as soon as the first checkpoint is in place (written atomically: it is whole or absent).
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(dir / "killed" / "checkpoint.pfb") && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(child.pid, SIGKILL);
    auto killed = finish(child, 60);
    ASSERT_EQ(killed.signal, SIGKILL) << "the run finished before it could be killed; " << killed.describe();
    ASSERT_FALSE(fs::exists(dir / "killed" / "pae.pfb"));
    // What the kill left is a loadable checkpoint.
    auto ck = io::BundleReader::open(dir / "killed" / "checkpoint.pfb");
    int at  = nlohmann::json::parse(ck.json())["training"]["step"].get<int>();
    EXPECT_GT(at, 0);
    EXPECT_LT(at, 300);

    auto resumed = run(train_args(dir / "killed", config), 300);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
    EXPECT_NE(resumed.err.find("resumed from " + std::to_string(at)), std::string::npos) << resumed.err;
    EXPECT_EQ(weights(dir / "full" / "pae.pfb"), weights(dir / "killed" / "pae.pfb"));
}

TEST(TrainPae, ChangedConfigRefusesToResume) {
    TempDir dir;
    auto first = run(train_args(dir / "m", tiny_config(dir, 30)), 300);
    ASSERT_EQ(first.exit_code, 0) << first.describe();
    nlohmann::json c = nlohmann::json::parse(read_file(dir / "tiny.json"));
    c["n_phases"]    = 16;
    write_file_atomic(dir / "other.json", c.dump());
    auto again = run(train_args(dir / "m", dir / "other.json"), 300);
    EXPECT_TRUE(is_input_error(again, {"checkpoint.pfb", "--restart"}));
    // The same config on other data is another training too.
    auto args = train_args(dir / "m", dir / "tiny.json");
    args.insert(args.end(), {"--train-split", "train_val"});
    auto other_split = run(args, 300);
    EXPECT_TRUE(is_input_error(other_split, {"checkpoint.pfb", "train_split", "'train'", "'train_val'"}));
    // The test split is held out.
    args.back()  = "test";
    auto on_test = run(args, 60);
    EXPECT_EQ(on_test.exit_code, 2) << on_test.describe();
    EXPECT_NE(on_test.err.find("--train-split"), std::string::npos) << on_test.err;
}

TEST(Recon, WritesTheContractJson) {
    TempDir dir;
    auto t = run(train_args(dir / "m", tiny_config(dir, 20)), 300);
    ASSERT_EQ(t.exit_code, 0) << t.describe();
    auto r = run({"recon", "--data", tiny_dataset().string(), "--model", (dir / "m").string(), "--split",
                  "all", "--json", (dir / "r.json").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto j          = nlohmann::json::parse(read_file(dir / "r.json"));
    std::string all = read_file(tiny_dataset() / "all.txt");
    EXPECT_EQ(j["clips"].get<long>(), std::count(all.begin(), all.end(), '\n'));
    EXPECT_GT(j["mpjpe_mm"].get<double>(), 0.0);
    EXPECT_LT(j["mpjpe_mm"].get<double>(), 1000.0);
    EXPECT_GE(j["global_mpjpe_mm"].get<double>(), 0.0);
    auto missing = run({"recon", "--data", tiny_dataset().string(), "--model", (dir / "none").string()});
    EXPECT_TRUE(is_input_error(missing, {"none"}));
}

}  // namespace
}  // namespace phasefusion::test

namespace phasefusion::test {
namespace {

TEST(Segments, PoolsRespectTheConfigAndPlotsArePng) {
    TempDir dir;
    auto r =
        run({"segments", "--data", tiny_dataset().string(), "--out", (dir / "pool.json").string(),
             "--min-length", "12", "--pool", "4", "--plot-dir", (dir / "png").string(), "--no-progress"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto pool       = nlohmann::json::parse(read_file(dir / "pool.json"));
    std::string all = read_file(tiny_dataset() / "all.txt");
    EXPECT_EQ(static_cast<long>(pool.size()), std::count(all.begin(), all.end(), '\n'));
    for (const auto& [id, list] : pool.items()) {
        ASSERT_GE(list.size(), 1u) << id;
        EXPECT_LE(list.size(), 4u) << id;
        for (size_t i = 0; i < list.size(); ++i) {
            EXPECT_GE(list[i]["te"].get<int>() - list[i]["ts"].get<int>(), 12) << id;
            if (i > 0) {
                EXPECT_LE(list[i - 1]["cost"].get<double>(), list[i]["cost"].get<double>()) << id;
            }
        }
    }
    size_t n_png = 0;
    for (const auto& e : fs::directory_iterator(dir / "png")) {
        EXPECT_EQ(read_file(e.path()).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
        ++n_png;
    }
    EXPECT_EQ(n_png, 2u);
}

TEST(Segments, ModelEmbeddingUsesATrainedPae) {
    TempDir dir;
    auto t = run(train_args(dir / "m", tiny_config(dir, 10)), 300);
    ASSERT_EQ(t.exit_code, 0) << t.describe();
    auto r = run({"segments", "--data", tiny_dataset().string(), "--out", (dir / "pool.json").string(),
                  "--embedding", "model", "--model", (dir / "m").string(), "--no-progress"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_FALSE(nlohmann::json::parse(read_file(dir / "pool.json")).empty());
    auto bad = run({"segments", "--data", tiny_dataset().string(), "--out", (dir / "p2.json").string(),
                    "--embedding", "model"});
    EXPECT_TRUE(is_input_error(bad, {"--model"}));
}

}  // namespace
}  // namespace phasefusion::test
