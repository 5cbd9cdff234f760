#include "model/torch_backend.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/bundle_file.h"
#include "phase/pae_model_file.h"

namespace phasefusion::model {
namespace fs = std::filesystem;
using nlohmann::json;

TorchBackend::TorchBackend(DiffusionModel model, phase::PhaseCodec codec)
    : gen_(std::move(model), std::move(codec)) {
    if (gen_.model().config.text_encoder == "builtin")
        vocabulary_ = text::WordVocabulary::parse(gen_.model().vocabulary, "the model");
}

std::unique_ptr<TorchBackend> TorchBackend::load(const fs::path& model) {
    std::optional<phase::PhaseCodec> codec;
    std::optional<diffusion::DiffusionModel> diff;
    if (fs::is_directory(model)) {
        codec.emplace(phase::PhaseCodec::load(model / phase::kPAEModelFile));
        diff.emplace(diffusion::load_diffusion_model(model));
    } else {
        PF_EXPECT_INPUT(fs::exists(model), (Where{model.string(), 0, "--model"}), "no such file");
        io::BundleReader r = io::BundleReader::open(model);
        const json doc     = json::parse(r.json());
        PF_EXPECT_INPUT(doc.contains("pae") && doc["pae"].contains("config"),
                        (Where{model.string(), 0, "pae.config"}), "missing");
        PF_EXPECT_INPUT(doc.contains("diffusion"), (Where{model.string(), 0, "diffusion"}), "missing");
        codec.emplace(phase::PhaseCodec::from_file(
            phase::load_pae_model_from(r, doc["pae"]["config"].dump(), "pae.", "pae.", true),
            model.string()));
        diff.emplace(diffusion::load_diffusion_model_from(r, doc["diffusion"].dump(), "diffusion."));
    }
    PF_EXPECT_INPUT(
        diff->n_phases == codec->n_phases() && diff->pose_dim == codec->feature_dim(),
        (Where{model.string(), 0, "n_phases"}),
        "the diffusion model ({} phases, {} features) does not fit the PAE ({} phases, {} features)",
        diff->n_phases, diff->pose_dim, codec->n_phases(), codec->feature_dim());
    return std::make_unique<TorchBackend>(std::move(*diff), std::move(*codec));
}

int TorchBackend::n_phases() const {
    return gen_.codec().n_phases();
}
int TorchBackend::feature_dim() const {
    return gen_.codec().feature_dim();
}
int TorchBackend::signal_channels() const {
    return gen_.codec().config().signal_channels();
}
int TorchBackend::diffusion_steps() const {
    return gen_.model().config.diffusion_steps;
}
std::string TorchBackend::text_encoder() const {
    return gen_.model().config.text_encoder;
}
const text::WordVocabulary* TorchBackend::vocabulary() const {
    return text_encoder() == "builtin" ? &vocabulary_ : nullptr;
}
void TorchBackend::set_threads(int n) const {
    if (n > 0) torch::set_num_threads(n);
}

std::vector<float> TorchBackend::text_feature(const std::string& text) const {
    torch::NoGradGuard no_grad;
    auto& net = *gen_.model().net.ptr();
    net.eval();
    auto f = net.text_encoder->encode({text}).contiguous();
    return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
}

GenerationBackend::Timing TorchBackend::predict_timing(const std::string& text) const {
    const auto t = gen_.model().predict_timing({text}).front();
    return {t.period, t.lead_in, t.lead_out};
}

std::vector<float> TorchBackend::sample_phase_params(const std::string& text, const std::vector<float>& pose,
                                                     const infer::SamplingOptions& o) const {
    torch::NoGradGuard no_grad;
    MotionRequest r;
    r.captions = {text};
    if (!pose.empty()) r.start_poses = {pose};
    r.sampler.kind           = o.ddpm ? diffusion::SamplerKind::DDPM : diffusion::SamplerKind::DDIM;
    r.sampler.steps          = o.steps;
    r.sampler.eta            = o.eta;
    r.sampler.seed           = o.seed;
    r.sampler.guidance.scale = o.guidance;
    r.sampler.guidance.mode =
        o.guidance == 1.0 ? diffusion::GuidanceMode::Off : diffusion::GuidanceMode::Batched;
    r.sampler.guidance.pose_scale = o.pose_scale;
    r.sampler.on_step             = o.on_step;
    torch::Tensor X               = gen_.sample_phase_params(r).contiguous();  // [1, 3, M]
    return std::vector<float>(X.data_ptr<float>(), X.data_ptr<float>() + X.numel());
}

std::vector<float> TorchBackend::signal(const std::vector<float>& X, const std::vector<float>& k,
                                        const std::vector<uint8_t>& periodic, int G, int T) const {
    torch::NoGradGuard no_grad;
    const int M = n_phases();
    auto Xt     = torch::from_blob(const_cast<float*>(X.data()), {1, 3, M}, torch::kFloat).expand({G, 3, M});
    auto kt     = torch::from_blob(const_cast<float*>(k.data()), {G, T}, torch::kFloat);
    auto pt = torch::from_blob(const_cast<uint8_t*>(periodic.data()), {G, T}, torch::kUInt8).to(torch::kBool);
    auto S  = gen_.codec().signal(Xt, kt, pt).transpose(1, 2).contiguous();  // [G, T, C]
    return std::vector<float>(S.data_ptr<float>(), S.data_ptr<float>() + S.numel());
}

int TorchBackend::receptive_radius() const {
    // Four convolutions of the decoder's kernel (phase/pae_model.cpp, conv_stack).
    const auto& c = gen_.codec().config();
    return 4 * ((c.kind == phase::PAEKind::Periodic ? c.decoder_kernel : c.deepphase_kernel) / 2);
}

std::vector<float> TorchBackend::decode_signal(const std::vector<float>& s, int G, int T) const {
    torch::NoGradGuard no_grad;
    const auto& codec = gen_.codec();
    auto S = torch::from_blob(const_cast<float*>(s.data()), {G, T, signal_channels()}, torch::kFloat)
                 .transpose(1, 2);  // [G, C, T]
    auto raw =
        (codec.decode_signal(S) * torch::tensor(codec.std()) + torch::tensor(codec.mean())).contiguous();
    return std::vector<float>(raw.data_ptr<float>(), raw.data_ptr<float>() + raw.numel());
}

}  // namespace phasefusion::model
