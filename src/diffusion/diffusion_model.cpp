#include "diffusion/diffusion_model.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/bundle_file.h"
#include "phase/pae_model_file.h"
#include "text/builtin_text_encoder.h"
#include "text/clip_text_encoder.h"

namespace phasefusion::diffusion {
namespace fs = std::filesystem;
using nlohmann::json;

DiffusionNetImpl::DiffusionNetImpl(Denoiser d, std::shared_ptr<text::TextEncoderImpl> t, bool timing_head)
    : denoiser(register_module("denoiser", std::move(d))), text_encoder(std::move(t)) {
    if (text_encoder->trainable()) register_module("text", text_encoder);
    if (timing_head) {
        const int64_t C = text_encoder->dim();
        timing = register_module("timing", torch::nn::Sequential(torch::nn::Linear(C, 128), torch::nn::SiLU(),
                                                                 torch::nn::Linear(128, 3)));
    }
}

torch::Tensor DiffusionNetImpl::timing_logits(const torch::Tensor& text_features) {
    PF_CHECK(!timing.is_empty(), "this model has no timing head");
    return timing->forward(text_features);
}

torch::Tensor timing_to_logits(const torch::Tensor& frames) {
    auto f = frames.to(torch::kFloat);
    return torch::stack({f.select(1, 0).clamp_min(1).log(), f.select(1, 1).clamp_min(0).log1p(),
                         f.select(1, 2).clamp_min(0).log1p()},
                        1);
}

torch::Tensor timing_from_logits(const torch::Tensor& logits) {
    return torch::stack({logits.select(1, 0).exp(), logits.select(1, 1).expm1().clamp_min(0),
                         logits.select(1, 2).expm1().clamp_min(0)},
                        1);
}

namespace {

std::shared_ptr<text::TextEncoderImpl> make_text_encoder(const DiffusionConfig& c,
                                                         const std::string& vocabulary,
                                                         const ClipSource& clip, const std::string& source) {
    if (c.text_encoder == "clip") {
        PF_EXPECT_INPUT(
            !clip.archive.empty() && !clip.vocab.empty(), (Where{source, 0, "--clip"}),
            "the CLIP text encoder needs --clip ViT-B-32.pt and --vocab bpe_simple_vocab_16e6.txt.gz");
        // Features are cached in memory per caption (training sees each caption many times).
        return std::make_shared<text::ClipTextEncoderImpl>(clip.archive, clip.vocab);
    }
    text::BuiltinTextConfig tc;
    tc.dim        = c.text_dim;
    tc.n_layers   = c.text_layers;
    tc.n_heads    = c.text_heads;
    tc.ff_dim     = c.text_ff_dim;
    tc.max_tokens = c.text_max_tokens;
    tc.dropout    = c.dropout;
    tc.word_dim   = c.text_word_dim;
    return std::make_shared<text::BuiltinTextEncoderImpl>(text::WordVocabulary::parse(vocabulary, source),
                                                          tc);
}

}  // namespace

DiffusionModel make_diffusion_model(const DiffusionConfig& c, int n_phases, int pose_dim,
                                    const std::string& vocabulary, const ClipSource& clip) {
    c.validate();
    DiffusionModel m;
    m.config     = c;
    m.n_phases   = n_phases;
    m.pose_dim   = pose_dim;
    m.vocabulary = vocabulary;
    auto text    = make_text_encoder(c, vocabulary, clip, "vocabulary");
    if (c.text_encoder == "clip") {
        m.clip          = clip;
        m.text_identity = static_cast<text::ClipTextEncoderImpl&>(*text).encoder_identity();
    }
    m.net   = DiffusionNet(Denoiser(c, n_phases, text->dim(), pose_dim), text, c.timing_head);
    m.stats = {torch::zeros({3, n_phases}), torch::ones({3, n_phases})};
    m.motion_mean.assign(pose_dim, 0.f);
    m.motion_std.assign(pose_dim, 1.f);
    return m;
}

torch::Tensor DiffusionModel::normalize_pose(const torch::Tensor& raw) const {
    PF_CHECK(raw.dim() == 2 && raw.size(1) == pose_dim, "pose must be [B, {}]", pose_dim);
    auto mean = torch::tensor(motion_mean), std = torch::tensor(motion_std);
    return (raw.to(torch::kFloat) - mean) / std;
}

X0Predictor DiffusionModel::predictor() const {
    auto d = net.ptr()->denoiser;
    return [d](const torch::Tensor& x, const torch::Tensor& n, const Condition& c) mutable {
        torch::NoGradGuard no_grad;
        return d->forward(x, n, c);
    };
}

torch::Tensor DiffusionModel::sample_phase_params(const std::vector<std::string>& captions,
                                                  const torch::Tensor& start_pose,
                                                  const SamplerOptions& o) const {
    torch::NoGradGuard no_grad;
    auto& net_ = *net.ptr();
    net_.eval();
    const auto B = static_cast<int64_t>(captions.size());
    Condition cond;
    cond.text      = net_.text_encoder->encode(captions);  // [B, C]
    cond.keep_text = torch::ones({B}, torch::kBool);
    if (start_pose.defined()) {
        PF_CHECK(start_pose.dim() == 2 && start_pose.size(0) == B && start_pose.size(1) == pose_dim,
                 "start pose must be [B, {}]", pose_dim);
        cond.pose      = start_pose.to(torch::kFloat);
        cond.keep_pose = torch::ones({B}, torch::kBool);
    } else {
        cond.pose      = torch::zeros({B, pose_dim});
        cond.keep_pose = torch::zeros({B}, torch::kBool);
    }
    auto zn = sample(schedule(), predictor(), cond, {B, 3, n_phases}, o);  // [B, 3, M] normalised Z
    return from_cartesian(stats.denormalize(zn));
}

std::vector<DiffusionModel::Timing> DiffusionModel::predict_timing(
    const std::vector<std::string>& captions) const {
    std::vector<Timing> out(captions.size(), Timing{period_frames, 0, 0});
    auto& n = *net.ptr();
    if (n.timing.is_empty() || captions.empty()) return out;
    torch::NoGradGuard no_grad;
    n.eval();
    auto frames = timing_from_logits(n.timing_logits(n.text_encoder->encode(captions)));  // [B, 3]
    auto a      = frames.accessor<float, 2>();
    for (size_t i = 0; i < captions.size(); ++i) {
        const auto r = static_cast<int64_t>(i);
        out[i]       = {a[r][0], a[r][1], a[r][2]};
    }
    return out;
}

void write_diffusion_model(const fs::path& path, const DiffusionModel& m,
                           const std::vector<std::pair<std::string, torch::Tensor>>& extra) {
    io::BundleWriter w;
    json j = {{"kind", "diffusion"},
              {"config", json::parse(m.config.to_json())},
              {"n_phases", m.n_phases},
              {"pose_dim", m.pose_dim},
              {"period_frames", m.period_frames},
              {"clip",
               {{"archive", m.clip.archive.string()},
                {"vocab", m.clip.vocab.string()},
                {"identity", m.text_identity}}},
              {"training", json::parse(m.training_json)}};
    w.set_json(j.dump());
    phase::add_tensor(w, "stats.latent_mean", m.stats.mean);
    phase::add_tensor(w, "stats.latent_std", m.stats.std);
    w.add_f32("stats.motion_mean", {m.pose_dim}, m.motion_mean);
    w.add_f32("stats.motion_std", {m.pose_dim}, m.motion_std);
    w.add_bytes("text.vocabulary", m.vocabulary);
    for (const auto& p : m.net->named_parameters()) phase::add_tensor(w, p.key(), p.value());
    for (const auto& p : m.net->named_buffers()) phase::add_tensor(w, p.key(), p.value());
    for (const auto& [name, t] : extra) phase::add_tensor(w, name, t);
    w.write(path);
}

namespace {

fs::path bundle_path(const fs::path& model) {
    fs::path path = fs::is_directory(model) ? model / kDiffusionModelFile : model;
    PF_EXPECT_INPUT(fs::exists(path), (Where{path.string(), 0, ""}),
                    "no diffusion model here; run 'phasefusion train-diffusion' first");
    return path;
}

void copy_weights(const io::BundleReader& r, DiffusionModel& m, const std::string& prefix = "") {
    for (auto& p : m.net->named_parameters()) phase::load_tensor(r, prefix + p.key(), p.value());
    for (auto& p : m.net->named_buffers()) phase::load_tensor(r, prefix + p.key(), p.value());
}

}  // namespace

DiffusionModel load_diffusion_model(const fs::path& model, const ClipSource& clip_override) {
    fs::path path      = bundle_path(model);
    io::BundleReader r = io::BundleReader::open(path);
    return load_diffusion_model_from(r, r.json(), "", clip_override);
}

DiffusionModel load_diffusion_model_from(const io::BundleReader& r, const std::string& doc_json,
                                         const std::string& prefix, const ClipSource& clip_override) {
    const fs::path path = r.source();
    json j;
    try {
        j = json::parse(doc_json);
    } catch (const json::exception& e) {
        PF_FAIL_INPUT((Where{path.string(), 0, "header"}), "bad JSON document: {}", e.what());
    }
    PF_EXPECT_INPUT(j.value("kind", "") == "diffusion", (Where{path.string(), 0, "kind"}),
                    "not a diffusion model file");
    PF_EXPECT_INPUT(j.contains("config"), (Where{path.string(), 0, "config"}), "the bundle has no config");
    auto config     = DiffusionConfig::from_json(j["config"].dump(), path.string());
    ClipSource clip = clip_override;
    std::string stored_identity;
    if (config.text_encoder == "clip") {
        const json c = j.value("clip", json::object());
        if (clip.empty()) clip = {c.value("archive", ""), c.value("vocab", "")};
        if (clip.vocab.empty()) clip.vocab = c.value("vocab", "");
        stored_identity = c.value("identity", "");
    }
    PF_EXPECT_INPUT(j.contains("n_phases") && j["n_phases"].is_number_integer() && j.contains("pose_dim") &&
                        j["pose_dim"].is_number_integer(),
                    (Where{path.string(), 0, "n_phases"}), "missing n_phases/pose_dim");
    const int M = j["n_phases"].get<int>(), D = j["pose_dim"].get<int>();
    PF_EXPECT_INPUT(M >= 1 && M <= 4096 && D >= 1 && D <= 4096, (Where{path.string(), 0, "n_phases"}),
                    "n_phases {} or pose_dim {} out of range", M, D);
    DiffusionModel m = make_diffusion_model(config, M, D, r.bytes(prefix + "text.vocabulary"), clip);
    PF_EXPECT_INPUT(
        m.text_identity == stored_identity, (Where{clip.archive.string(), 0, "identity"}),
        "these CLIP weights are not the ones {} was trained with; pass the original --clip archive",
        path.string());
    m.period_frames = j.value("period_frames", 0.0);
    m.training_json = j.value("training", json::object()).dump();
    m.stats.mean    = torch::zeros({3, M});
    m.stats.std     = torch::ones({3, M});
    phase::load_tensor(r, prefix + "stats.latent_mean", m.stats.mean);
    phase::load_tensor(r, prefix + "stats.latent_std", m.stats.std);
    m.motion_mean = r.f32(prefix + "stats.motion_mean", {D});
    m.motion_std  = r.f32(prefix + "stats.motion_std", {D});
    copy_weights(r, m, prefix);
    m.net->eval();
    return m;
}

void load_diffusion_weights(const fs::path& path, DiffusionModel& m) {
    copy_weights(io::BundleReader::open(path), m);
}

}  // namespace phasefusion::diffusion
