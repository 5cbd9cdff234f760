#include "data/dataset_dir.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_lines.h"
#include "io/npy.h"

namespace phasefusion::data {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> read_id_list(const fs::path& path) {
    std::vector<std::string> ids;
    for_each_line(read_file(path), [&](long line, std::string_view text) {
        size_t first = text.find_first_not_of(" \t"), last = text.find_last_not_of(" \t");
        if (first == std::string_view::npos) return;
        std::string id(text.substr(first, last - first + 1));
        PF_EXPECT_INPUT(id.find('/') == std::string::npos && id != "." && id != "..",
                        (Where{path.string(), line, ""}), "'{}' is not a clip ID (IDs are file stems)", id);
        ids.push_back(std::move(id));
    });
    return ids;
}

std::vector<size_t> npy_shape(const fs::path& path) {
    return io::read_npy_header(path).shape;
}

}  // namespace

DatasetDir::DatasetDir(fs::path root) : root_(std::move(root)) {
    PF_EXPECT_INPUT(fs::is_directory(root_), (Where{root_.string(), 0, ""}), "not a folder");
    bool any = fs::is_directory(root_ / "new_joint_vecs");
    for (const char* s : {"train.txt", "val.txt", "test.txt", "all.txt"}) any = any || fs::exists(root_ / s);
    PF_EXPECT_INPUT(
        any, (Where{root_.string(), 0, ""}),
        "not a dataset folder: expected new_joint_vecs/ and train.txt/val.txt/test.txt (HumanML3D "
        "layout); make one with 'phasefusion import'");
}

std::vector<std::string> DatasetDir::available_splits() const {
    std::vector<std::string> out;
    for (const char* s : {"train", "val", "test", "train_val", "all"})
        if (fs::exists(root_ / (std::string(s) + ".txt"))) out.emplace_back(s);
    return out;
}

std::vector<std::string> DatasetDir::split_ids(const std::string& split) const {
    fs::path file = root_ / (split + ".txt");
    if (fs::exists(file)) return read_id_list(file);
    if (split == "all" || split == "train_val") {
        std::vector<std::string> ids;
        std::set<std::string> seen;
        for (const char* s : {"train", "val", "test"}) {
            if (split == "train_val" && std::string(s) == "test") continue;
            if (!fs::exists(root_ / (std::string(s) + ".txt"))) continue;
            for (auto& id : read_id_list(root_ / (std::string(s) + ".txt")))
                if (seen.insert(id).second) ids.push_back(id);
        }
        PF_EXPECT_INPUT(!ids.empty(), (Where{file.string(), 0, ""}), "no split files in the dataset folder");
        return ids;
    }
    PF_FAIL_INPUT((Where{file.string(), 0, ""}), "split file missing; this dataset has: {}",
                  fmt::format("{}", fmt::join(available_splits(), ", ")));
}

fs::path DatasetDir::joints_path(const std::string& id) const {
    return root_ / "new_joints" / (id + ".npy");
}
fs::path DatasetDir::features_path(const std::string& id) const {
    return root_ / "new_joint_vecs" / (id + ".npy");
}
fs::path DatasetDir::texts_path(const std::string& id) const {
    return root_ / "texts" / (id + ".txt");
}

motion::FeatureFrames DatasetDir::read_features(const std::string& id) const {
    io::NpyArray a = io::read_npy(features_path(id));
    PF_EXPECT_INPUT(a.shape.size() == 2 && a.shape[0] > 0, (Where{features_path(id).string(), 0, "shape"}),
                    "expected features [T, D], got {}", io::shape_to_string(a.shape));
    motion::FeatureFrames f(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]));
    for (size_t i = 0; i < a.values.size(); ++i) f.values[i] = static_cast<float>(a.values[i]);
    return f;
}

motion::JointPositions DatasetDir::read_joints(const std::string& id) const {
    io::NpyArray a = io::read_npy(joints_path(id));
    PF_EXPECT_INPUT(a.shape.size() == 3 && a.shape[2] == 3, (Where{joints_path(id).string(), 0, "shape"}),
                    "expected joints [T, J, 3], got {}", io::shape_to_string(a.shape));
    motion::JointPositions j(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]));
    j.xyz = std::move(a.values);
    return j;
}

std::vector<Caption> DatasetDir::read_captions(const std::string& id) const {
    fs::path p = texts_path(id);
    return parse_texts(read_file(p), p.string());
}

bool DatasetDir::has_stats() const {
    return fs::exists(root_ / "Mean.npy") && fs::exists(root_ / "Std.npy");
}

static std::vector<float> read_vector(const fs::path& p) {
    io::NpyArray a = io::read_npy(p);
    PF_EXPECT_INPUT(a.shape.size() == 1, (Where{p.string(), 0, "shape"}), "expected [D], got {}",
                    io::shape_to_string(a.shape));
    return {a.values.begin(), a.values.end()};
}

std::vector<float> DatasetDir::read_mean() const {
    return read_vector(root_ / "Mean.npy");
}
std::vector<float> DatasetDir::read_std() const {
    return read_vector(root_ / "Std.npy");
}

std::optional<std::string> DatasetDir::meta_json() const {
    if (!fs::exists(root_ / "meta.json")) return std::nullopt;
    return read_file(root_ / "meta.json");
}

DatasetSummary summarize_dataset(const DatasetDir& dir) {
    DatasetSummary s;
    auto problem = [&](std::string p) {
        if (s.problems.size() < 10) s.problems.push_back(std::move(p));
    };
    if (auto meta = dir.meta_json()) {
        try {
            auto j = nlohmann::json::parse(*meta);
            if (j.contains("fps")) s.fps = j["fps"].get<double>();
        } catch (const std::exception& e) {
            problem(std::string("meta.json: ") + e.what());
        }
    }
    std::set<std::string> all;
    for (const char* split : {"train", "val", "test"}) {
        if (!fs::exists(dir.root() / (std::string(split) + ".txt"))) continue;
        auto ids              = dir.split_ids(split);
        s.split_counts[split] = ids.size();
        all.insert(ids.begin(), ids.end());
    }
    if (all.empty())
        for (const auto& e : fs::directory_iterator(dir.root() / "new_joint_vecs"))
            if (e.path().extension() == ".npy") all.insert(e.path().stem().string());
    s.n_clips = all.size();
    for (const auto& id : all) {
        if (fs::exists(dir.features_path(id))) {
            try {
                auto shape = npy_shape(dir.features_path(id));
                if (shape.size() == 2) {
                    s.n_feature_frames += static_cast<long long>(shape[0]);
                    if (s.feature_dim == 0) s.feature_dim = static_cast<int>(shape[1]);
                    if (static_cast<int>(shape[1]) != s.feature_dim)
                        problem(fmt::format("{}: {} columns, others have {}", id, shape[1], s.feature_dim));
                } else {
                    problem(fmt::format("{}: features have shape {}", id, io::shape_to_string(shape)));
                }
            } catch (const Error& e) {
                problem(e.what());
            }
        } else {
            ++s.n_missing_features;
            problem(fmt::format("{}: no new_joint_vecs/{}.npy", id, id));
        }
        if (fs::exists(dir.joints_path(id))) {
            if (s.n_joints == 0) {
                try {
                    auto shape = npy_shape(dir.joints_path(id));
                    if (shape.size() == 3) s.n_joints = static_cast<int>(shape[1]);
                } catch (const Error& e) {
                    problem(e.what());
                }
            }
        } else {
            ++s.n_missing_joints;
        }
        if (fs::exists(dir.texts_path(id))) {
            try {
                s.n_captions += dir.read_captions(id).size();
            } catch (const Error& e) {
                problem(e.what());
            }
        } else {
            ++s.n_missing_texts;
        }
    }
    s.has_stats = dir.has_stats();
    return s;
}

}  // namespace phasefusion::data
