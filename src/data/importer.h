#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "data/splits.h"

namespace phasefusion::data {

// `phasefusion import`: a folder of BVH files plus a labels TSV -> a dataset directory in
// HumanML3D's layout (joints, features, texts, splits, Mean/Std) with our meta.json.
struct ImportConfig {
    std::filesystem::path bvh_dir;
    std::filesystem::path labels;
    std::filesystem::path out;
    std::string rig    = "auto";  // auto | built-in name | map file
    double fps         = 20.0;
    double max_seconds = 9.8;  // longer takes are cut into windows (HumanML3D: 196 frames)
    double min_seconds = 0.5;  // shorter takes (or last windows) are skipped
    SplitConfig splits;
    bool overwrite = false;  // replace an existing output folder
    bool strict    = false;  // any skipped file is an error (nothing is written)
    int threads    = 0;      // 0: all cores
    bool quiet     = false;  // no progress bar

    void validate() const;
};

struct ImportSummary {
    size_t n_rows = 0, n_takes = 0, n_clips = 0;
    long long n_joint_frames = 0, n_feature_frames = 0;
    double seconds_of_motion = 0, wall_seconds = 0;
    std::map<std::string, size_t> split_clips;                 // clips (windows) per split
    std::map<std::string, size_t> rigs;                        // takes per rig map used
    std::vector<std::pair<std::string, std::string>> skipped;  // (file, why)
    int n_zero_std_groups = 0;
};

// Writes the whole folder under a temporary name and renames it into place at the end: a failed
// or interrupted import leaves nothing. Bad files are skipped and reported unless strict is set;
// a run where nothing could be imported is an error.
ImportSummary import_bvh_dataset(const ImportConfig& config);

}  // namespace phasefusion::data
