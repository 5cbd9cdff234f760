#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "data/dataset_texts.h"
#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::data {

// A dataset directory in HumanML3D's layout (DESIGN.md), read unchanged, real HumanML3D or KIT-ML
// or one that `phasefusion import` wrote:
//   new_joints/ID.npy [T, J, 3], new_joint_vecs/ID.npy [T-1, D], texts/ID.txt,
//   train.txt val.txt test.txt, Mean.npy Std.npy [D], and optionally our meta.json.
class DatasetDir {
  public:
    // Checks that the folder exists and has at least one split file or a new_joint_vecs folder.
    explicit DatasetDir(std::filesystem::path root);

    const std::filesystem::path& root() const { return root_; }

    // IDs of a split ("train", "val", "test", "all", "train_val"); "all" falls back to the union
    // of train/val/test when all.txt is missing. Errors name the split file.
    std::vector<std::string> split_ids(const std::string& split) const;
    std::vector<std::string> available_splits() const;

    std::filesystem::path joints_path(const std::string& id) const;
    std::filesystem::path features_path(const std::string& id) const;
    std::filesystem::path texts_path(const std::string& id) const;

    motion::FeatureFrames read_features(const std::string& id) const;  // dim from the file
    motion::JointPositions read_joints(const std::string& id) const;   // joint count from the file
    std::vector<Caption> read_captions(const std::string& id) const;

    bool has_stats() const;
    std::vector<float> read_mean() const;
    std::vector<float> read_std() const;

    // meta.json as text when present.
    std::optional<std::string> meta_json() const;

  private:
    std::filesystem::path root_;
};

// What `phasefusion info DATASET_DIR` prints.
struct DatasetSummary {
    std::map<std::string, size_t> split_counts;
    size_t n_clips = 0, n_missing_features = 0, n_missing_joints = 0, n_missing_texts = 0;
    size_t n_captions          = 0;
    long long n_feature_frames = 0;
    int feature_dim = 0, n_joints = 0;
    bool has_stats = false;
    double fps     = 20.0;
    std::vector<std::string> problems;  // first few, for the report
};

// Reads every clip's npy header and texts (not the arrays), so it is quick on HumanML3D's 29k clips.
DatasetSummary summarize_dataset(const DatasetDir& dir);

}  // namespace phasefusion::data
