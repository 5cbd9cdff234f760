#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace phasefusion::data {

// `phasefusion merge`: several dataset directories (each from `import`, or real HumanML3D-layout
// folders) -> one. Clips keep their IDs and their split: a take that was test in its source stays
// test, so the splits stay per source. Mean/Std are computed anew over the merged train split.
// IDs must be unique across the sources (Bandai's file names carry their dataset; CMU's do not
// collide with them): a repeated ID is an error naming both sources, never a silent overwrite.
struct MergeConfig {
    std::vector<std::filesystem::path> inputs;
    std::filesystem::path out;
    bool overwrite = false;
};

struct MergeSummary {
    size_t n_clips             = 0;
    long long n_feature_frames = 0;
    std::map<std::string, size_t> split_clips;                 // clips per split over all sources
    std::vector<std::pair<std::string, size_t>> source_clips;  // (source folder, clips), input order
    int n_zero_std_groups = 0;
};

// Atomic like import: the folder is built under a temporary name and renamed at the end.
MergeSummary merge_datasets(const MergeConfig& config);

}  // namespace phasefusion::data
