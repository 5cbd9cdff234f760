#include "infer/infer_model.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json parse_json(const std::string& text, const std::string& source) {
    try {
        return json::parse(text);
    } catch (const json::exception& e) {
        PF_FAIL_INPUT((Where{source, 0, "header"}), "bad JSON document: {}", e.what());
    }
}

}  // namespace

InferModel InferModel::load(const fs::path& model) {
    if (!fs::is_directory(model)) {
        PF_EXPECT_INPUT(fs::exists(model), (Where{model.string(), 0, "--model"}), "no such file");
        return from_packed(io::BundleReader::open(model));
    }
    // A folder: two bundles, the PAE's statistics unprefixed.
    const fs::path pp = model / "pae.pfb", dp = model / "diffusion.pfb";
    PF_EXPECT_INPUT(fs::exists(pp) && fs::exists(dp), (Where{model.string(), 0, "--model"}),
                    "a model folder needs pae.pfb and diffusion.pfb");
    const auto pae = io::BundleReader::open(pp), diff = io::BundleReader::open(dp);
    const json pd = parse_json(pae.json(), pp.string());
    PF_EXPECT_INPUT(pd.value("kind", "") == "pae" && pd.contains("config"), (Where{pp.string(), 0, "kind"}),
                    "not a PAE model file");
    return build(pae, diff, pd["config"], parse_json(diff.json(), dp.string()), "", "");
}

InferModel InferModel::from_packed(const io::BundleReader& r) {
    const json doc = parse_json(r.json(), r.source());
    PF_EXPECT_INPUT(doc.contains("pae") && doc["pae"].contains("config"),
                    (Where{r.source(), 0, "pae.config"}), "missing");
    PF_EXPECT_INPUT(doc.contains("diffusion"), (Where{r.source(), 0, "diffusion"}), "missing");
    return build(r, r, doc["pae"]["config"], doc["diffusion"], "pae.", "diffusion.");
}

InferModel InferModel::build(const io::BundleReader& pr, const io::BundleReader& dr, const json& pae_config,
                             const json& diff_doc, const std::string& stats_prefix,
                             const std::string& diff_prefix) {
    const std::string pae_prefix = "pae.";
    const std::string src        = dr.source();
    PF_EXPECT_INPUT(pae_config.value("kind", "periodic") == "periodic",
                    (Where{pr.source(), 0, "config.kind"}),
                    "a DeepPhase model has no phase parameters to diffuse; train a periodic PAE");
    PF_EXPECT_INPUT(diff_doc.value("kind", "") == "diffusion" && diff_doc.contains("config"),
                    (Where{src, 0, "kind"}), "not a diffusion model");

    InferModel m;
    m.config_ = diffusion::DiffusionConfig::from_json(diff_doc["config"].dump(), src);
    PF_EXPECT_INPUT(diff_doc.contains("n_phases") && diff_doc["n_phases"].is_number_integer() &&
                        diff_doc.contains("pose_dim") && diff_doc["pose_dim"].is_number_integer(),
                    (Where{src, 0, "n_phases"}), "missing n_phases/pose_dim");
    m.n_phases_      = diff_doc["n_phases"].get<int>();
    m.pose_dim_      = diff_doc["pose_dim"].get<int>();
    m.period_frames_ = diff_doc.value("period_frames", 0.0);
    const int M = m.n_phases_, D = m.pose_dim_;
    PF_EXPECT_INPUT(M >= 1 && M <= 4096 && D >= 1 && D <= 4096, (Where{src, 0, "n_phases"}),
                    "n_phases {} or pose_dim {} out of range", M, D);
    m.latent_mean_  = dr.f32(diff_prefix + "stats.latent_mean", {3, M});
    m.latent_std_   = dr.f32(diff_prefix + "stats.latent_std", {3, M});
    m.motion_mean_  = dr.f32(diff_prefix + "stats.motion_mean", {D});
    m.motion_std_   = dr.f32(diff_prefix + "stats.motion_std", {D});
    auto vocabulary = text::WordVocabulary::parse(dr.bytes(diff_prefix + "text.vocabulary"), src);
    m.text_.emplace(TextEncoder::read(dr, diff_prefix + "text.", m.config_, std::move(vocabulary)));
    m.denoiser_.emplace(Denoiser::read(dr, diff_prefix + "denoiser.", m.config_, M, m.text_->dim(), D));
    if (m.config_.timing_head) {
        m.timing1_.emplace(Linear::read(dr, diff_prefix + "timing.0", m.text_->dim(), -1));
        m.timing2_.emplace(Linear::read(dr, diff_prefix + "timing.2", m.timing1_->out, 3));
    }
    m.decoder_.emplace(PAEDecoder::read(pr, pae_prefix, stats_prefix, pae_config.value("sin_only", false)));
    PF_EXPECT_INPUT(
        m.decoder_->n_phases() == M && m.decoder_->feature_dim() == D, (Where{src, 0, "n_phases"}),
        "the diffusion model ({} phases, {} features) does not fit the PAE ({} phases, {} features)", M, D,
        m.decoder_->n_phases(), m.decoder_->feature_dim());
    m.schedule_ = ScheduleTable::make(m.config_.schedule, m.config_.diffusion_steps);
    return m;
}

InferModel::Timing InferModel::predict_timing(const std::vector<float>& f) const {
    if (!timing1_) return {period_frames_, 0, 0};
    std::vector<float> h(timing1_->out), logits(3);
    timing1_->forward(f.data(), 1, h.data());
    silu_inplace(h.data(), h.size());
    timing2_->forward(h.data(), 1, logits.data());
    // diffusion::timing_from_logits, in float as there.
    return {std::exp(logits[0]), std::max(0.f, std::expm1(logits[1])), std::max(0.f, std::expm1(logits[2]))};
}

std::vector<float> InferModel::sample_phase_params(const std::vector<float>& text,
                                                   const std::vector<float>& raw_pose,
                                                   const SamplingOptions& o) const {
    PF_CHECK(static_cast<int>(text.size()) == text_->dim(), "text feature must have {} values", text_->dim());
    std::vector<float> pose;
    if (!raw_pose.empty()) {
        PF_EXPECT_INPUT(static_cast<int>(raw_pose.size()) == pose_dim_, (Where{"", 0, "--start-pose"}),
                        "a start pose has {} values, the model expects {}", raw_pose.size(), pose_dim_);
        pose.resize(pose_dim_);
        for (int i = 0; i < pose_dim_; ++i) pose[i] = (raw_pose[i] - motion_mean_[i]) / motion_std_[i];
    }
    if (!o.ddpm)
        PF_EXPECT_INPUT(o.steps >= 1 && o.steps <= config_.diffusion_steps, (Where{"", 0, "--steps"}),
                        "at most {} DDIM steps for this model", config_.diffusion_steps);
    std::vector<float> z =
        sample_latent(schedule_, *denoiser_, text.data(), pose.empty() ? nullptr : pose.data(), o);
    // Denormalise, then from the Cartesian form (diffusion/phase_latent.h) to (a, p, o).
    const int M = n_phases_;
    for (size_t i = 0; i < z.size(); ++i) z[i] = z[i] * latent_std_[i] + latent_mean_[i];
    std::vector<float> X(3 * static_cast<size_t>(M));
    for (int m = 0; m < M; ++m) {
        const float u = z[m], v = z[M + m];
        X[m]         = std::sqrt(u * u + v * v + 1e-12f);
        X[M + m]     = static_cast<float>(std::atan2(v, u) / (2 * M_PI));
        X[2 * M + m] = z[2 * M + m];
    }
    return X;
}

}  // namespace phasefusion::infer
