// `merge`: two tiny HumanML3D-layout folders built here -> one. IDs and splits per source, files
// carried over byte for byte, Mean/Std recomputed over the merged train split, provenance in
// meta.json, and the refusals (repeated IDs, one input, mixed fps) leaving no output behind.
#include "data/dataset_merge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/dataset_dir.h"
#include "data/feature_stats.h"
#include "io/npy.h"
#include "motion/hml_layout.h"
#include "support/temp_dir.h"

namespace phasefusion::data {
namespace {

namespace fs = std::filesystem;

constexpr int kJoints = 22, kDim = 263;

struct Source {
    std::map<std::string, std::vector<std::string>> splits;  // "train" -> IDs
    double fps = 20;
    std::string licence;
};

std::vector<std::string> lines_of(const fs::path& p) {
    std::vector<std::string> out;
    const std::string text = read_file(p);
    for (size_t pos = 0; pos < text.size();) {
        size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        if (end > pos) out.push_back(text.substr(pos, end - pos));
        pos = end + 1;
    }
    return out;
}

std::vector<std::string> concat(std::initializer_list<std::vector<std::string>> parts) {
    std::vector<std::string> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

class DatasetMergeTest : public ::testing::Test {
  protected:
    // A dataset folder with clips of 6 + (index % 4) frames; every value depends on the clip, so
    // the merged statistics see which clips were train.
    fs::path write_source(const std::string& name, const Source& s) {
        fs::path root = dir_ / name;
        for (const char* sub : {"new_joints", "new_joint_vecs", "texts"}) fs::create_directories(root / sub);
        for (const auto& [split, ids] : s.splits) {
            std::string list;
            for (const auto& id : ids) {
                list += id + "\n";
                const int n_frames = 6 + static_cast<int>(n_written_ % 4);
                const double seed  = 0.37 * static_cast<double>(++n_written_);
                std::vector<float> joints(static_cast<size_t>(n_frames) * kJoints * 3);
                for (size_t i = 0; i < joints.size(); ++i)
                    joints[i] = static_cast<float>(std::sin(seed + 0.01 * static_cast<double>(i)));
                motion::FeatureFrames f(n_frames - 1, kDim);
                for (size_t i = 0; i < f.values.size(); ++i)
                    f.values[i] = static_cast<float>(std::cos(seed * 3 + 0.013 * static_cast<double>(i)) *
                                                     static_cast<double>(1 + i % 7));
                io::write_npy_f32(root / "new_joints" / (id + ".npy"),
                                  {size_t(n_frames), size_t{kJoints}, size_t{3}},
                                  std::span<const float>(joints));
                io::write_npy_f32(root / "new_joint_vecs" / (id + ".npy"),
                                  {size_t(n_frames - 1), size_t{kDim}}, std::span<const float>(f.values));
                write_file_atomic(root / "texts" / (id + ".txt"),
                                  "a person walks forward " + id + ".#a/DET person/NOUN walk/VERB#0.0#0.0\n");
                features_[id] = std::move(f);
            }
            write_file_atomic(root / (split + ".txt"), list);
        }
        std::vector<float> zeros(kDim, 0.f), ones(kDim, 1.f);
        io::write_npy_f32(root / "Mean.npy", {size_t{kDim}}, std::span<const float>(zeros));
        io::write_npy_f32(root / "Std.npy", {size_t{kDim}}, std::span<const float>(ones));
        nlohmann::json meta = {{"fps", s.fps}, {"licence", s.licence}, {"source", name}};
        write_file_atomic(root / "meta.json", meta.dump());
        return root;
    }

    Source source_a() const {
        return {{{"train", {"a_001", "a_002", "a_003"}}, {"val", {"a_004"}}, {"test", {"a_005"}}},
                20,
                "CC BY-NC-SA 4.0"};
    }
    Source source_b() const {
        return {{{"train", {"b_001", "b_002"}}, {"val", {"b_003"}}, {"test", {"b_004", "b_005"}}}, 20, "CMU"};
    }

    test::TempDir dir_;
    std::map<std::string, motion::FeatureFrames> features_;
    size_t n_written_ = 0;
};

TEST_F(DatasetMergeTest, KeepsIdsAndSplitsPerSourceAndRecomputesStats) {
    const fs::path a = write_source("a", source_a()), b = write_source("b", source_b());
    MergeConfig config;
    config.inputs       = {a, b};
    config.out          = dir_ / "merged";
    MergeSummary s      = merge_datasets(config);
    const fs::path& out = config.out;

    EXPECT_EQ(s.n_clips, 10u);
    EXPECT_EQ(s.split_clips, (std::map<std::string, size_t>{{"test", 3}, {"train", 5}, {"val", 2}}));
    ASSERT_EQ(s.source_clips.size(), 2u);
    EXPECT_EQ(s.source_clips[0], (std::pair<std::string, size_t>{a.string(), 5}));
    EXPECT_EQ(s.source_clips[1], (std::pair<std::string, size_t>{b.string(), 5}));
    long long frames = 0;
    for (const auto& [id, f] : features_) frames += f.n_frames;
    EXPECT_EQ(s.n_feature_frames, frames);

    // Splits: each merged list is the sources' lists in input order.
    const auto train = concat({source_a().splits["train"], source_b().splits["train"]});
    const auto val   = concat({source_a().splits["val"], source_b().splits["val"]});
    const auto test  = concat({source_a().splits["test"], source_b().splits["test"]});
    EXPECT_EQ(lines_of(out / "train.txt"), train);
    EXPECT_EQ(lines_of(out / "val.txt"), val);
    EXPECT_EQ(lines_of(out / "test.txt"), test);
    EXPECT_EQ(lines_of(out / "train_val.txt"), concat({train, val}));
    EXPECT_EQ(lines_of(out / "all.txt"), concat({train, val, test}));
    DatasetDir merged(out);
    EXPECT_EQ(merged.split_ids("all"), concat({train, val, test}));

    // Every clip's files are there with the source's bytes.
    for (const auto& [root, src] : {std::pair{a, source_a()}, std::pair{b, source_b()}})
        for (const auto& [split, ids] : src.splits)
            for (const auto& id : ids) {
                SCOPED_TRACE(id);
                for (const std::string& sub :
                     {"new_joints/" + id + ".npy", "new_joint_vecs/" + id + ".npy", "texts/" + id + ".txt"}) {
                    ASSERT_TRUE(fs::exists(out / sub)) << sub;
                    EXPECT_EQ(read_file(out / sub), read_file(root / sub)) << sub;
                }
            }

    // Mean/Std: computed over the merged train features (not copied from a source).
    std::vector<const motion::FeatureFrames*> train_features;
    for (const auto& id : train) train_features.push_back(&features_.at(id));
    const FeatureStats want = compute_feature_stats(train_features, motion::HmlLayout(kJoints));
    const io::NpyArray mean = io::read_npy(out / "Mean.npy"), std = io::read_npy(out / "Std.npy");
    ASSERT_EQ(mean.shape, (std::vector<size_t>{kDim}));
    ASSERT_EQ(std.shape, (std::vector<size_t>{kDim}));
    double max_abs_mean = 0;
    for (int k = 0; k < kDim; ++k) {
        EXPECT_NEAR(mean.values[k], want.mean[k], 1e-6) << "column " << k;
        EXPECT_NEAR(std.values[k], want.std[k], 1e-6) << "column " << k;
        max_abs_mean = std::max(max_abs_mean, std::abs(mean.values[k]));
    }
    EXPECT_GT(max_abs_mean, 0.01);  // the sources' Mean.npy are all zeros
    // The val and test clips are not in the statistics.
    std::vector<const motion::FeatureFrames*> with_val = train_features;
    for (const auto& id : val) with_val.push_back(&features_.at(id));
    EXPECT_NE(compute_feature_stats(with_val, motion::HmlLayout(kJoints)).mean, want.mean);

    // meta.json lists both sources in input order, with their licences.
    const auto meta = nlohmann::json::parse(read_file(out / "meta.json"));
    ASSERT_EQ(meta["sources"].size(), 2u);
    EXPECT_EQ(meta["sources"][0]["folder"], fs::absolute(a).lexically_normal().string());
    EXPECT_EQ(meta["sources"][1]["folder"], fs::absolute(b).lexically_normal().string());
    EXPECT_EQ(meta["sources"][0]["clips"], 5);
    EXPECT_EQ(meta["sources"][1]["clips"], 5);
    EXPECT_EQ(meta["sources"][0]["licence"], "CC BY-NC-SA 4.0");
    EXPECT_EQ(meta["sources"][1]["licence"], "CMU");
    EXPECT_EQ(meta["licence"], "CC BY-NC-SA 4.0; CMU");
    EXPECT_EQ(meta["fps"], 20.0);
    EXPECT_EQ(meta["feature_dim"], kDim);
    EXPECT_EQ(meta["skeleton"], "t2m");
    ASSERT_EQ(meta["clips"].size(), 10u);
    for (const auto& c : meta["clips"]) {
        const std::string id = c["id"];
        EXPECT_EQ(c["source"], (id[0] == 'a' ? a : b).string()) << id;
    }
    // Nothing else beside the three folders (no temporaries).
    EXPECT_EQ(test::count_entries(dir_.path()), 3u);
}

// Runs merge_datasets expecting BadInput; returns its what().
std::string merge_error(const MergeConfig& config) {
    try {
        merge_datasets(config);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "merge succeeded";
    return "";
}

TEST_F(DatasetMergeTest, RepeatedIdNamesBothSourcesAndWritesNothing) {
    Source b = source_b();
    b.splits["test"].push_back("a_002");  // train in a, test in b
    const fs::path pa = write_source("a", source_a()), pb = write_source("b", b);
    MergeConfig config;
    config.inputs         = {pa, pb};
    config.out            = dir_ / "merged";
    const std::string msg = merge_error(config);
    EXPECT_NE(msg.find("a_002"), std::string::npos) << msg;
    EXPECT_NE(msg.find(pa.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(pb.string()), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(config.out));
    EXPECT_EQ(test::count_entries(dir_.path()), 2u);  // a and b only: no temporary folder left
}

TEST_F(DatasetMergeTest, FewerThanTwoInputsIsBadInput) {
    const fs::path a = write_source("a", source_a());
    MergeConfig config;
    config.out = dir_ / "merged";
    for (const auto& inputs : {std::vector<fs::path>{}, std::vector<fs::path>{a}}) {
        config.inputs         = inputs;
        const std::string msg = merge_error(config);
        EXPECT_NE(msg.find("at least two"), std::string::npos) << msg;
        EXPECT_FALSE(fs::exists(config.out));
    }
    EXPECT_EQ(test::count_entries(dir_.path()), 1u);
}

TEST_F(DatasetMergeTest, SourcesWithDifferentFpsAreRefused) {
    Source b          = source_b();
    b.fps             = 30;
    const fs::path pa = write_source("a", source_a()), pb = write_source("b", b);
    MergeConfig config;
    config.inputs         = {pa, pb};
    config.out            = dir_ / "merged";
    const std::string msg = merge_error(config);
    EXPECT_NE(msg.find(pb.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("fps"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(config.out));
    EXPECT_EQ(test::count_entries(dir_.path()), 2u);
}

TEST_F(DatasetMergeTest, NonNumericFpsInMetaIsBadInputNamingTheSource) {
    const fs::path pa = write_source("a", source_a()), pb = write_source("b", source_b());
    write_file_atomic(pb / "meta.json", R"({"fps": "twenty", "licence": "CMU"})");
    MergeConfig config;
    config.inputs = {pa, pb};
    config.out    = dir_ / "merged";
    try {
        merge_datasets(config);
        ADD_FAILURE() << "merge succeeded";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        EXPECT_NE(std::string(e.what()).find(pb.string()), std::string::npos) << e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a phasefusion::Error: " << e.what();
    }
    EXPECT_FALSE(fs::exists(config.out));
}

}  // namespace
}  // namespace phasefusion::data
