// train-pae end to end on a tiny configuration: a run killed with SIGKILL after a checkpoint and
// resumed ends with exactly the weights of an uninterrupted run; recon writes the contract JSON and
// a trained PAE beats the mean pose.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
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

// MPJPE of the mean pose: every frame of `ids` predicted by the mean root-relative pose of those
// frames, read here from the features' named layout (root height at 3, then 21 joints' positions
// relative to the root's ground point from 4), in mm. Root-relative joints as recon measures them:
// the root at the origin, the others lowered by the root's height.
double mean_pose_mpjpe_mm(const fs::path& data, const std::string& list) {
    constexpr int kJoints = 22, kD = 263;
    std::vector<std::vector<double>> poses;  // [frames][22 * 3]
    std::istringstream ids(read_file(data / list));
    for (std::string id; std::getline(ids, id);) {
        if (id.empty()) continue;
        const auto f = io::read_npy(data / "new_joint_vecs" / (id + ".npy"));
        EXPECT_EQ(f.shape.size(), 2u) << id;
        EXPECT_EQ(f.shape[1], static_cast<size_t>(kD)) << id;
        for (size_t t = 0; t < f.shape[0]; ++t) {
            const double* row = &f.values[t * kD];
            std::vector<double> p(kJoints * 3, 0.0);
            for (int j = 1; j < kJoints; ++j)
                for (int a = 0; a < 3; ++a) p[j * 3 + a] = row[4 + (j - 1) * 3 + a] - (a == 1 ? row[3] : 0.0);
            poses.push_back(std::move(p));
        }
    }
    EXPECT_FALSE(poses.empty());
    std::vector<double> mean(kJoints * 3, 0.0);
    for (const auto& p : poses)
        for (size_t i = 0; i < p.size(); ++i) mean[i] += p[i] / static_cast<double>(poses.size());
    double sum = 0;
    for (const auto& p : poses)
        for (int j = 0; j < kJoints; ++j)
            sum += std::hypot(p[j * 3] - mean[j * 3], p[j * 3 + 1] - mean[j * 3 + 1],
                              p[j * 3 + 2] - mean[j * 3 + 2]) /
                   kJoints;
    return 1000.0 * sum / static_cast<double>(poses.size());
}

TEST(Recon, WritesTheContractJsonAndBeatsTheMeanPose) {
    TempDir dir;
    auto t = run(train_args(dir / "m", tiny_config(dir, 300)), 300);
    ASSERT_EQ(t.exit_code, 0) << t.describe();
    auto r = run({"recon", "--data", tiny_dataset().string(), "--model", (dir / "m").string(), "--split",
                  "all", "--json", (dir / "r.json").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto j          = nlohmann::json::parse(read_file(dir / "r.json"));
    std::string all = read_file(tiny_dataset() / "all.txt");
    EXPECT_EQ(j["clips"].get<long>(), std::count(all.begin(), all.end(), '\n'));
    const double baseline = mean_pose_mpjpe_mm(tiny_dataset(), "all.txt");
    std::printf("recon: MPJPE %.2f mm, global %.2f mm; the mean pose %.2f mm\n", j["mpjpe_mm"].get<double>(),
                j["global_mpjpe_mm"].get<double>(), baseline);
    // A PAE that learned only the mean pose scores the baseline: 20 steps measured 83.3 mm against
    // 83.1 mm. 300 steps measured 51.4 mm; requiring 80 % of the baseline leaves it a margin.
    EXPECT_GT(j["mpjpe_mm"].get<double>(), 0.0);
    EXPECT_LT(j["mpjpe_mm"].get<double>(), 0.8 * baseline);
    EXPECT_GT(j["global_mpjpe_mm"].get<double>(), 0.0);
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
