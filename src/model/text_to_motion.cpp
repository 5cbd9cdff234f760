#include "model/text_to_motion.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "core/runtime.h"
#include "core/sha256.h"
#include "diffusion/diffusion_model.h"
#include "model/motion_generator.h"
#include "io/bundle_file.h"
#include "motion/hml_recover.h"
#include "motion/hml_skeleton.h"
#include "phase/pae_model_file.h"
#include "phase/phase_codec.h"
#include "text/word_vocabulary.h"

namespace phasefusion::model {
namespace fs = std::filesystem;
using nlohmann::json;

struct TextToMotion::Impl {
    ModelInfo info;
    std::optional<MotionGenerator> gen;  // the pipeline; set once loaded
    text::WordVocabulary vocabulary;
    const diffusion::DiffusionModel& diffusion() const { return gen->model(); }
    const phase::PhaseCodec& codec() const { return gen->codec(); }
};

TextToMotion::TextToMotion(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextToMotion::TextToMotion(TextToMotion&&) noexcept            = default;
TextToMotion& TextToMotion::operator=(TextToMotion&&) noexcept = default;
TextToMotion::~TextToMotion()                                  = default;

TextToMotion TextToMotion::load(const fs::path& model) {
    auto impl = std::make_unique<Impl>();
    std::optional<phase::PhaseCodec> codec;
    std::optional<diffusion::DiffusionModel> diff;
    if (fs::is_directory(model)) {
        codec.emplace(phase::PhaseCodec::load(model / phase::kPAEModelFile));
        diff.emplace(diffusion::load_diffusion_model(model));
        impl->info.path    = model;
        impl->info.name    = model.filename().string();
        impl->info.digest  = sha256_file(model / diffusion::kDiffusionModelFile);
        impl->info.licence = "unknown (a model folder; pack it with phasefusion pack-model to record one)";
    } else {
        PF_EXPECT_INPUT(fs::exists(model), (Where{model.string(), 0, "--model"}), "no such file");
        impl->info         = read_model_info(model);
        io::BundleReader r = io::BundleReader::open(model);
        const json doc     = json::parse(r.json());
        PF_EXPECT_INPUT(doc.contains("pae") && doc["pae"].contains("config"), (Where{model.string(), 0, "pae.config"}),
                        "missing");
        PF_EXPECT_INPUT(doc.contains("diffusion"), (Where{model.string(), 0, "diffusion"}), "missing");
        codec.emplace(phase::PhaseCodec::from_file(
            phase::load_pae_model_from(r, doc["pae"]["config"].dump(), "pae.", "pae.", true), model.string()));
        diff.emplace(diffusion::load_diffusion_model_from(r, doc["diffusion"].dump(), "diffusion."));
    }
    PF_EXPECT_INPUT(diff->n_phases == codec->n_phases() && diff->pose_dim == codec->feature_dim(),
                    (Where{model.string(), 0, "n_phases"}),
                    "the diffusion model ({} phases, {} features) does not fit the PAE ({} phases, {} features)",
                    diff->n_phases, diff->pose_dim, codec->n_phases(), codec->feature_dim());
    impl->vocabulary = text::WordVocabulary::parse(diff->vocabulary, model.string());
    impl->gen.emplace(std::move(*diff), std::move(*codec));
    return TextToMotion(std::move(impl));
}

const ModelInfo& TextToMotion::info() const { return impl_->info; }
int TextToMotion::feature_dim() const { return impl_->codec().feature_dim(); }
const phase::PhaseCodec& TextToMotion::codec() const { return impl_->codec(); }

std::vector<std::string> TextToMotion::unknown_words(const std::string& text) const {
    std::vector<std::string> out;
    if (impl_->diffusion().config.text_encoder != "builtin") return out;
    for (const auto& w : text::WordVocabulary::split_words(text)) {
        const auto ids = impl_->vocabulary.encode(w, 1);
        if (ids.front() == text::WordVocabulary::kUnknown &&
            std::find(out.begin(), out.end(), w) == out.end())
            out.push_back(w);
    }
    return out;
}

compose::SegmentTiming TextToMotion::predict_timing(const std::string& text) const {
    const auto t = impl_->diffusion().predict_timing({text}).front();
    // The head's output is a regression: keep it inside what a time grid can use (an untrained or
    // tiny head can say 0.9 frames). Models without timing or period get the old default, 40.
    compose::SegmentTiming s;
    s.period   = t.period > 0 ? std::clamp(t.period, 2.0, 2000.0) : 40.0;
    s.lead_in  = std::clamp(t.lead_in, 0.0, 2000.0);
    s.lead_out = std::clamp(t.lead_out, 0.0, 2000.0);
    return s;
}

std::vector<float> TextToMotion::text_feature(const std::string& text) const {
    torch::NoGradGuard no_grad;
    auto& net = *impl_->diffusion().net.ptr();
    net.eval();
    auto f = net.text_encoder->encode({text}).contiguous();
    return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
}

GeneratedMotion TextToMotion::generate(const GenerateRequest& q) const {
    PF_EXPECT_INPUT(q.n_frames >= 1, (Where{"", 0, "--frames"}), "must be >= 1, got {}", q.n_frames);
    PF_EXPECT_INPUT(q.period == 0 || (q.period >= 1 && q.period <= 100000), (Where{"", 0, "--period"}),
                    "must be a number of frames in [1, 100000], got {}", q.period);
    torch::set_num_threads(q.threads > 0 ? q.threads : runtime_threads());
    torch::NoGradGuard no_grad;
    GeneratedMotion out;
    out.predicted                 = predict_timing(q.text);
    compose::SegmentTiming timing = out.predicted;
    if (q.period > 0) timing.period = q.period;
    out.grid = compose::plan_time_grid(q.n_frames, timing);

    MotionRequest r;
    r.captions               = {q.text};
    r.n_frames               = q.n_frames;
    r.sampler.kind           = q.ddpm ? diffusion::SamplerKind::DDPM : diffusion::SamplerKind::DDIM;
    r.sampler.steps          = q.steps;
    r.sampler.eta            = q.eta;
    r.sampler.seed           = q.seed;
    r.sampler.guidance.scale = q.guidance;
    r.sampler.guidance.mode  = q.guidance == 1.0 ? diffusion::GuidanceMode::Off : diffusion::GuidanceMode::Batched;
    const int total          = q.ddpm ? impl_->diffusion().config.diffusion_steps : q.steps;
    int done                 = 0;
    r.sampler.on_step        = [&] {
        ++done;
        if (q.on_step) q.on_step(done, total);
    };
    torch::Tensor X      = impl_->gen->sample_phase_params(r);  // [1, 3, M]
    out.n_denoiser_calls = done;

    const int T   = q.n_frames;
    auto k        = torch::from_blob(out.grid.k.data(), {1, T}, torch::kFloat).clone();
    auto periodic = torch::from_blob(out.grid.periodic.data(), {1, T}, torch::kUInt8).clone().to(torch::kBool);
    out.features  = std::move(impl_->gen->decode_grid(X, k, periodic).front());
    const auto& sk =
        out.features.dim == motion::kit_skeleton().feature_dim() ? motion::kit_skeleton() : motion::t2m_skeleton();
    out.joints = motion::recover_from_ric(out.features, sk.n_joints());
    return out;
}

}  // namespace phasefusion::model
