#include "data/dataset_merge.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/dataset_dir.h"
#include "data/feature_stats.h"
#include "io/npy.h"
#include "motion/hml_layout.h"
#include "motion/hml_skeleton.h"

namespace fs = std::filesystem;

namespace phasefusion::data {

namespace {

// Hard links where the file system allows (the sources are large and never rewritten in place:
// every writer here renames a new file over the old), a copy otherwise.
void link_or_copy(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::create_hard_link(from, to, ec);
    if (ec) fs::copy_file(from, to);
}

}  // namespace

MergeSummary merge_datasets(const MergeConfig& config) {
    PF_EXPECT_INPUT(config.inputs.size() >= 2, (Where{"", 0, "--in"}),
                    "give at least two dataset folders, got {}", config.inputs.size());
    std::vector<DatasetDir> dirs;
    for (const auto& p : config.inputs) dirs.emplace_back(p);

    MergeSummary summary;
    std::map<std::string, std::string> owner;  // id -> source folder
    std::map<std::string, std::vector<std::string>> splits;
    nlohmann::json sources = nlohmann::json::array(), clips = nlohmann::json::array();
    double fps = 0;
    int dim    = 0;
    AtomicDirectory out(config.out, config.overwrite);
    for (const char* sub : {"new_joints", "new_joint_vecs", "texts"}) fs::create_directory(out.path() / sub);
    std::vector<motion::FeatureFrames> train_features;

    for (const auto& dir : dirs) {
        const std::string src = dir.root().string();
        nlohmann::json meta   = nlohmann::json::object();
        if (auto text = dir.meta_json()) meta = nlohmann::json::parse(*text, nullptr, false);
        const bool has_fps = meta.is_object() && meta.contains("fps");
        PF_EXPECT_INPUT(!has_fps || meta["fps"].is_number(), (Where{src, 0, "meta.json fps"}),
                        "must be a number of frames per second, got {}", has_fps ? meta["fps"].dump() : "");
        const double src_fps = has_fps ? meta["fps"].get<double>() : 20.0;
        if (fps == 0) fps = src_fps;
        PF_EXPECT_INPUT(std::abs(src_fps - fps) < 1e-9, (Where{src, 0, "meta.json fps"}),
                        "{} fps, but the first source has {} fps; import all sources at one --fps", src_fps,
                        fps);
        size_t n = 0;
        for (const char* split : {"train", "val", "test"}) {
            if (!fs::exists(dir.root() / (std::string(split) + ".txt"))) continue;
            for (const auto& id : dir.split_ids(split)) {
                auto [it, fresh] = owner.emplace(id, src);
                PF_EXPECT_INPUT(fresh, (Where{src, 0, std::string(split) + ".txt"}),
                                "clip ID {} is also in {}; merged sources need distinct IDs", id, it->second);
                motion::FeatureFrames f = dir.read_features(id);
                if (dim == 0) dim = f.dim;
                PF_EXPECT_INPUT(f.dim == dim, (Where{dir.features_path(id).string(), 0, "shape"}),
                                "{} feature columns, the first source has {}", f.dim, dim);
                link_or_copy(dir.features_path(id), out.path() / "new_joint_vecs" / (id + ".npy"));
                link_or_copy(dir.joints_path(id), out.path() / "new_joints" / (id + ".npy"));
                if (fs::exists(dir.texts_path(id)))
                    link_or_copy(dir.texts_path(id), out.path() / "texts" / (id + ".txt"));
                splits[split].push_back(id);
                summary.n_feature_frames += f.n_frames;
                ++summary.split_clips[split];
                ++n;
                clips.push_back({{"id", id}, {"split", split}, {"source", src}});
                if (std::string(split) == "train") train_features.push_back(std::move(f));
            }
        }
        summary.source_clips.emplace_back(src, n);
        summary.n_clips += n;
        sources.push_back(
            {{"folder", fs::absolute(dir.root()).lexically_normal().string()},
             {"clips", n},
             {"licence", meta.is_object() && meta.contains("licence") ? meta["licence"] : "unknown"},
             {"meta_source", meta.is_object() && meta.contains("source") ? meta["source"] : ""}});
    }
    PF_EXPECT_INPUT(!train_features.empty(), (Where{"", 0, "train.txt"}), "no source has train clips");

    std::vector<const motion::FeatureFrames*> ptrs;
    for (const auto& f : train_features) ptrs.push_back(&f);
    const int n_joints = dim == motion::kit_skeleton().feature_dim() ? motion::kit_skeleton().n_joints()
                                                                     : motion::t2m_skeleton().n_joints();
    FeatureStats stats = compute_feature_stats(ptrs, motion::HmlLayout(n_joints));
    summary.n_zero_std_groups = stats.n_zero_groups;
    io::write_npy_f32(out.path() / "Mean.npy", {stats.mean.size()}, std::span<const float>(stats.mean));
    io::write_npy_f32(out.path() / "Std.npy", {stats.std.size()}, std::span<const float>(stats.std));

    auto write_list = [&](const std::string& name, std::initializer_list<const char*> which) {
        std::string text;
        for (const char* s : which)
            for (const auto& id : splits[s]) text += id + "\n";
        write_file_atomic(out.path() / (name + ".txt"), text);
    };
    write_list("train", {"train"});
    write_list("val", {"val"});
    write_list("test", {"test"});
    write_list("train_val", {"train", "val"});
    write_list("all", {"train", "val", "test"});

    std::set<std::string> licences;
    for (const auto& s : sources)
        licences.insert(s["licence"].is_string() ? s["licence"].get<std::string>() : "unknown");
    std::string licence;
    for (const auto& l : licences) licence += (licence.empty() ? "" : "; ") + l;
    nlohmann::json meta = {
        {"format", "phasefusion-dataset"},
        {"format_version", 1},
        {"source", "merge"},
        {"sources", sources},
        {"licence", licence},
        {"fps", fps},
        {"skeleton", n_joints == 21 ? "kit" : "t2m"},
        {"feature_dim", dim},
        {"stats", {{"split", "train"}, {"zero_std_groups_set_to_1", stats.n_zero_groups}}},
        {"clips", clips},
    };
    write_file_atomic(out.path() / "meta.json", meta.dump(1) + "\n");
    out.commit();
    return summary;
}

}  // namespace phasefusion::data
