// The clean-up stage through `generate` with the bundled model (issue 29): one rigid skeleton in
// every joint output, the JSON's contacts, pinned feet, and --no-cleanup giving what the builds
// before the clean-up wrote (tests/fixtures/no_cleanup/, made by the command in its README).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bvh_reader.h"
#include "io/npy.h"
#include "motion/hml_skeleton.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kFrames = 80;

RunResult generate(const std::vector<std::string>& extra) {
    std::vector<std::string> a = {
        "generate", "a person walks forward", "--frames", std::to_string(kFrames), "--seed", "1", "--threads",
        "1",        "--no-progress"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run(a, 120);
}

// [T][J] -> xyz from the viewer's JSON.
motion::Vec3 joint_of(const json& m, int t, int j) {
    const auto& p = m["joints"][t][j];
    return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

TEST(Cleanup, EveryJointOutputIsOneRigidSkeletonWithContacts) {
    TempDir dir;
    const fs::path js = dir / "w.json", bvh = dir / "w.bvh", npy = dir / "j.npy";
    ASSERT_EQ(generate({"-o", js.string(), "--joints", npy.string()}).exit_code, 0);
    ASSERT_EQ(generate({"-o", bvh.string()}).exit_code, 0);
    const json m = json::parse(read_file(js));
    EXPECT_EQ(m["format_version"].get<int>(), 2);
    ASSERT_EQ(m["contacts"].size(), static_cast<size_t>(kFrames));
    int touching = 0;
    for (const auto& row : m["contacts"]) {
        ASSERT_EQ(row.size(), 4u);
        for (const auto& v : row) {
            ASSERT_TRUE(v == 0 || v == 1) << v;
            touching += v.get<int>();
        }
    }
    EXPECT_GT(touching, kFrames);  // a walk: about one foot down at every frame
    EXPECT_TRUE(m["provenance"]["request"]["cleanup"].get<bool>());

    // Bone lengths: constant to the JSON's 6 decimals (micrometres).
    const auto& sk = motion::t2m_skeleton();
    for (int j = 1; j < 22; ++j) {
        double lo = 1e9, hi = 0;
        for (int t = 0; t < kFrames; ++t) {
            const double l = motion::norm(joint_of(m, t, j) - joint_of(m, t, sk.parents[j]));
            lo = std::min(lo, l), hi = std::max(hi, l);
        }
        EXPECT_LT(hi - lo, 5e-6) << sk.joint_names[j];
    }
    // The BVH's forward kinematics, the npy and the JSON are the same joints (to their rounding).
    const io::BVHFile b               = io::read_bvh(bvh);
    const motion::JointPositions p    = io::bvh_positions(b);
    const motion::SkeletonHierarchy h = io::bvh_skeleton(b);
    ASSERT_EQ(p.n_frames, kFrames);
    ASSERT_EQ(p.n_joints, 22);
    const auto joints = io::read_npy(npy);
    double worst_bvh = 0, worst_npy = 0;
    for (int t = 0; t < kFrames; ++t)
        for (int bj = 0; bj < 22; ++bj) {
            int j = 0;  // BVH order is depth-first
            while (j < 22 && sk.joint_names[j] != h.names[bj]) ++j;
            ASSERT_LT(j, 22) << h.names[bj];
            const motion::Vec3 want = joint_of(m, t, j);
            worst_bvh               = std::max(worst_bvh, motion::norm(p.at(t, bj) * 0.01 - want));
            const size_t k          = (static_cast<size_t>(t) * 22 + j) * 3;
            const motion::Vec3 n{joints.values[k], joints.values[k + 1], joints.values[k + 2]};
            worst_npy = std::max(worst_npy, motion::norm(n - want));
        }
    EXPECT_LT(worst_bvh, 1e-4);  // the BVH's printed digits
    EXPECT_LT(worst_npy, 2e-6);  // float32 against 6 decimals

    // Pinned feet: while a contact joint is down in two frames running, it stays put.
    const int foot_joint[4] = {7, 10, 8, 11};
    double speed            = 0;
    int pairs               = 0;
    for (int t = 1; t < kFrames; ++t)
        for (int c = 0; c < 4; ++c) {
            if (m["contacts"][t][c] != 1 || m["contacts"][t - 1][c] != 1) continue;
            const motion::Vec3 d = joint_of(m, t, foot_joint[c]) - joint_of(m, t - 1, foot_joint[c]);
            speed += std::hypot(d.x, d.z) * 20;
            ++pairs;
        }
    ASSERT_GT(pairs, 0);
    EXPECT_LT(speed / pairs, 0.05);  // m/s, the goal
}

TEST(Cleanup, NoCleanupWritesWhatTheBuildsBeforeItWrote) {
    TempDir dir;
    const fs::path js = dir / "raw.json", bvh = dir / "raw.bvh";
    ASSERT_EQ(generate({"--no-cleanup", "-o", js.string()}).exit_code, 0);
    ASSERT_EQ(generate({"--no-cleanup", "-o", bvh.string()}).exit_code, 0);
    const fs::path ref = fs::path(PF_SOURCE_DIR) / "tests/fixtures/no_cleanup";
    // The same hierarchy and frame layout, the same numbers to a tolerance (the reference was made
    // on one machine's OpenBLAS kernels; on this one they agree to the last digit, docs/cleanup.md).
    const io::BVHFile got = io::read_bvh(bvh), want = io::read_bvh(ref / "walk.bvh");
    ASSERT_EQ(got.joints.size(), want.joints.size());
    for (size_t j = 0; j < got.joints.size(); ++j) EXPECT_EQ(got.joints[j].name, want.joints[j].name);
    ASSERT_EQ(got.values.size(), want.values.size());
    double worst = 0;
    for (size_t i = 0; i < got.values.size(); ++i)
        worst = std::max(worst, std::abs(got.values[i] - want.values[i]));
    EXPECT_LT(worst, 0.05);  // centimetres and degrees
    const json a = json::parse(read_file(js)), b = json::parse(read_file(ref / "walk.json"));
    EXPECT_EQ(a["format_version"].get<int>(), 1);
    EXPECT_FALSE(a.contains("contacts"));
    EXPECT_FALSE(a["provenance"]["request"].contains("cleanup"));
    EXPECT_EQ(a["provenance"]["request"], b["provenance"]["request"]);
    ASSERT_EQ(a["joints"].size(), b["joints"].size());
    double worst_j = 0;
    for (size_t t = 0; t < a["joints"].size(); ++t)
        for (int j = 0; j < 22; ++j)
            worst_j = std::max(worst_j, motion::norm(joint_of(a, static_cast<int>(t), j) -
                                                     joint_of(b, static_cast<int>(t), j)));
    EXPECT_LT(worst_j, 5e-4);  // metres
}

TEST(Cleanup, RawGivesTheRecoveredJointsBesideTheContacts) {
    TempDir dir;
    const fs::path raw = dir / "raw.json", clean = dir / "clean.json";
    ASSERT_EQ(generate({"--raw", "-o", raw.string()}).exit_code, 0);
    ASSERT_EQ(generate({"--no-cleanup", "-o", clean.string()}).exit_code, 0);
    const json a = json::parse(read_file(raw)), b = json::parse(read_file(clean));
    EXPECT_EQ(a["joints"], b["joints"]);  // the same process and seed: the same recovered joints
    EXPECT_EQ(a["contacts"].size(), static_cast<size_t>(kFrames));
    auto r = generate({"--raw", "--no-cleanup", "-o", (dir / "x.json").string()});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_FALSE(fs::exists(dir / "x.json"));
}

}  // namespace
}  // namespace phasefusion::test
