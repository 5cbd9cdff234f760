#include <cctype>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "command.h"
#include "core/error.h"
#include "data/dataset_dir.h"
#include "io/bvh_reader.h"
#include "io/npy.h"
#include "io/rig_map.h"
#include "model/model_file.h"

namespace phasefusion::cli {
namespace {

nlohmann::json describe_dataset(const std::filesystem::path& path) {
    data::DatasetDir dir(path);
    data::DatasetSummary s = data::summarize_dataset(dir);
    nlohmann::json j       = {
              {"kind", "dataset"},
              {"path", path.string()},
              {"clips", s.n_clips},
              {"splits", s.split_counts},
              {"feature_frames", s.n_feature_frames},
              {"seconds", static_cast<double>(s.n_feature_frames) / s.fps},
              {"fps", s.fps},
              {"feature_dim", s.feature_dim},
              {"joints", s.n_joints},
              {"captions", s.n_captions},
              {"mean_std", s.has_stats},
              {"missing",
               {{"features", s.n_missing_features}, {"joints", s.n_missing_joints}, {"texts", s.n_missing_texts}}},
              {"problems", s.problems}};
    return j;
}

nlohmann::json describe_npy(const std::filesystem::path& path) {
    io::NpyHeader h  = io::read_npy_header(path);
    const char* type = h.dtype == io::NpyDType::Float32   ? "float32"
                       : h.dtype == io::NpyDType::Float64 ? "float64"
                       : h.dtype == io::NpyDType::Int64   ? "int64"
                                                          : "int32";
    nlohmann::json j = {{"kind", "npy"}, {"path", path.string()}, {"dtype", type}, {"shape", h.shape}};
    if (h.shape.size() == 2 && (h.shape[1] == 263 || h.shape[1] == 251)) {
        j["looks_like"] = h.shape[1] == 263 ? "HumanML3D features (t2m)" : "KIT-ML features";
        j["frames"]     = h.shape[0];
        j["seconds"]    = static_cast<double>(h.shape[0]) / (h.shape[1] == 263 ? 20.0 : 12.5);
    } else if (h.shape.size() == 3 && h.shape[2] == 3) {
        j["looks_like"] = fmt::format("joint positions, {} joints", h.shape[1]);
        j["frames"]     = h.shape[0];
    }
    return j;
}

nlohmann::json describe_bvh(const std::filesystem::path& path) {
    io::BVHFile bvh  = io::read_bvh(path);
    nlohmann::json j = {{"kind", "bvh"},
                        {"path", path.string()},
                        {"joints", bvh.n_real_joints()},
                        {"channels", bvh.n_channels},
                        {"frames", bvh.n_frames},
                        {"fps", bvh.fps()},
                        {"seconds", bvh.n_frames / bvh.fps()},
                        {"root", bvh.joints.empty() ? "" : bvh.joints.front().name},
                        {"position_channels", std::string(io::to_string(bvh.position_mode))}};
    try {
        j["rig"] = io::select_rig_map("auto", bvh).name;
    } catch (const Error& e) {
        j["rig"] = "unknown (pass --rig NAME or a map file to import)";
    }
    return j;
}

// The model file: what it is, its licence, how it was made, the words it knows and the captions it
// was trained on. The human form lists the captions' words and says how many more words it has.
nlohmann::json describe_model(const std::filesystem::path& path, bool full) {
    model::ModelInfo m  = model::read_model_info(path);
    nlohmann::json doc  = nlohmann::json::parse(m.doc_json);
    nlohmann::json prov = doc.value("provenance", nlohmann::json::object());
    // The caption words come first in the vocabulary (trainer order); the rest are GloVe words.
    std::vector<std::string> caption_words;
    {
        std::set<std::string> in_captions;
        for (const auto& c : m.captions) {
            std::string w;
            for (char ch : c + " ") {
                if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '\'')
                    w += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
                else if (!w.empty())
                    in_captions.insert(w), w.clear();
            }
        }
        for (const auto& w : m.vocabulary)
            if (in_captions.count(w)) caption_words.push_back(w);
    }
    nlohmann::json j = {{"kind", "model"},
                        {"path", path.string()},
                        {"name", m.name},
                        {"licence", m.licence},
                        {"format_version", m.format_version},
                        {"sha256", m.digest},
                        {"bytes", m.file_bytes},
                        {"fps", m.fps},
                        {"precision", doc.value("precision", "")},
                        {"vocabulary_size", m.vocabulary.size()},
                        {"caption_words", caption_words},
                        {"captions", m.captions}};
    if (prov.contains("summary")) j["training"] = prov["summary"];
    if (full) {
        j["vocabulary"] = m.vocabulary;
        j["provenance"] = prov;
    }
    return j;
}

void print_human(const nlohmann::json& j) {
    for (const auto& [k, v] : j.items()) {
        if (v.is_array() && v.empty()) continue;
        std::printf("%-16s %s\n", (k + ":").c_str(),
                    v.is_string() ? v.get<std::string>().c_str() : v.dump().c_str());
    }
}

}  // namespace

RunFn setup_info(CLI::App& app) {
    struct Options {
        std::string path;
        bool json = false;
    };
    auto o = std::make_shared<Options>();
    app.add_option("path", o->path, "A dataset folder, an .npy or .bvh file, or a model file (.pfb)")
        ->required();
    app.add_flag("--json", o->json, "Print one JSON object instead of text");
    return [o]() {
        std::filesystem::path p(o->path);
        PF_EXPECT_INPUT(std::filesystem::exists(p), (Where{o->path, 0, ""}), "no such file or folder");
        nlohmann::json j;
        std::string ext = p.extension().string();
        for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (std::filesystem::is_directory(p))
            j = describe_dataset(p);
        else if (ext == ".npy")
            j = describe_npy(p);
        else if (ext == ".bvh")
            j = describe_bvh(p);
        else if (ext == ".pfb" && model::is_model_file(p))
            j = describe_model(p, o->json);
        else
            PF_FAIL_INPUT(
                (Where{o->path, 0, ""}),
                "unknown kind of file: expected a dataset folder, .npy, .bvh or a model file (.pfb)");
        if (o->json)
            std::printf("%s\n", j.dump().c_str());
        else
            print_human(j);
        return 0;
    };
}

}  // namespace phasefusion::cli
