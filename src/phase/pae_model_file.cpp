#include "phase/pae_model_file.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "phase/pae_model.h"

namespace phasefusion::phase {
namespace fs = std::filesystem;
using nlohmann::json;

void add_tensor(io::BundleWriter& w, const std::string& name, const torch::Tensor& t) {
    auto c = t.detach().contiguous().to(torch::kFloat);
    w.add_f32(name, c.sizes().vec(),
              std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel()));
}

void load_tensor(const io::BundleReader& r, const std::string& name, torch::Tensor& dst) {
    auto v = r.f32(name, dst.sizes().vec());
    torch::NoGradGuard no_grad;
    dst.copy_(torch::from_blob(v.data(), dst.sizes(), torch::kFloat));
}

void write_pae_model(const fs::path& path, MotionAutoencoderImpl& model, const PAEConfig& c,
                     const std::vector<float>& mean, const std::vector<float>& std,
                     const std::string& training_json,
                     const std::vector<std::pair<std::string, torch::Tensor>>& extra_tensors) {
    io::BundleWriter w;
    json j = {
        {"kind", "pae"}, {"config", json::parse(c.to_json())}, {"training", json::parse(training_json)}};
    w.set_json(j.dump());
    w.add_f32("stats.motion_mean", {static_cast<int64_t>(mean.size())}, mean);
    w.add_f32("stats.motion_std", {static_cast<int64_t>(std.size())}, std);
    for (const auto& p : model.named_parameters()) add_tensor(w, "pae." + p.key(), p.value());
    for (const auto& p : model.named_buffers()) add_tensor(w, "pae." + p.key(), p.value());
    for (const auto& [name, t] : extra_tensors) add_tensor(w, name, t);
    w.write(path);
}

PAEModelFile load_pae_model(const fs::path& model) {
    const fs::path path = fs::is_directory(model) ? model / kPAEModelFile : model;
    PF_EXPECT_INPUT(fs::exists(path), (Where{path.string(), 0, ""}),
                    "no trained autoencoder here; run 'phasefusion train-pae'");
    io::BundleReader r = io::BundleReader::open(path);
    json j             = json::parse(r.json());
    PF_EXPECT_INPUT(j.value("kind", "") == "pae", (Where{path.string(), 0, "kind"}), "not a PAE model file");
    PAEModelFile m  = load_pae_model_from(r, j["config"].dump(), "pae.", "", false);
    m.training_json = j.value("training", json::object()).dump();
    return m;
}

bool is_pae_decoder_entry(const std::string& name) {
    return name.rfind("decoder", 0) == 0 || name == "frequencies";
}

PAEModelFile load_pae_model_from(const io::BundleReader& r, const std::string& config_json,
                                 const std::string& prefix, const std::string& stats_prefix,
                                 bool decoder_only) {
    PAEModelFile m;
    m.config        = PAEConfig::from_json(config_json, r.source());
    m.training_json = "{}";
    m.mean          = r.f32(stats_prefix + "stats.motion_mean", {-1});
    m.std           = r.f32(stats_prefix + "stats.motion_std", {static_cast<int64_t>(m.mean.size())});
    m.model         = make_autoencoder(m.config, static_cast<int>(m.mean.size()));
    auto read       = [&](const std::string& key, torch::Tensor& t) {
        if (decoder_only && !is_pae_decoder_entry(key) && !r.has(prefix + key)) return;
        load_tensor(r, prefix + key, t);
    };
    for (auto& p : m.model->named_parameters()) read(p.key(), p.value());
    for (auto& p : m.model->named_buffers()) read(p.key(), p.value());
    return m;
}

}  // namespace phasefusion::phase
