#include "phase/phase_codec.h"

#include "core/error.h"
#include "phase/pae_model_file.h"

namespace phasefusion::phase {

PhaseCodec PhaseCodec::load(const std::filesystem::path& model) {
    return from_file(load_pae_model(model), model.string());
}

PhaseCodec PhaseCodec::from_file(PAEModelFile file, const std::string& source) {
    PF_EXPECT_INPUT(file.config.kind == PAEKind::Periodic, (Where{source, 0, "config.kind"}),
                    "a DeepPhase model has no phase parameters to diffuse; train a periodic PAE");
    PhaseCodec codec;
    codec.config_ = file.config;
    codec.mean_   = std::move(file.mean);
    codec.std_    = std::move(file.std);
    codec.model_  = std::static_pointer_cast<PeriodicPAEImpl>(file.model);
    codec.model_->eval();
    for (auto& p : codec.model_->parameters()) p.set_requires_grad(false);
    return codec;
}

torch::Tensor PhaseCodec::encode(const torch::Tensor& encoder_input) const {
    PhaseParamsTensor p = model_->encode(encoder_input);
    return torch::stack({p.amplitude, p.phase, p.offset}, 1);  // [B, 3, M]
}

torch::Tensor PhaseCodec::decode(const torch::Tensor& X, const torch::Tensor& k,
                                 const torch::Tensor& periodic) const {
    return decode_signal(signal(X, k, periodic));
}

torch::Tensor PhaseCodec::signal(const torch::Tensor& X, const torch::Tensor& k,
                                 const torch::Tensor& periodic) const {
    PF_CHECK(X.dim() == 3 && X.size(1) == 3 && X.size(2) == config_.n_phases, "X must be [B, 3, {}]",
             config_.n_phases);
    PhaseParamsTensor p{X.select(1, 0), X.select(1, 1), X.select(1, 2)};
    return model_->signal(p, k, periodic);
}

torch::Tensor PhaseCodec::decode_signal(const torch::Tensor& signal) const {
    return model_->decode(signal);
}

std::pair<torch::Tensor, torch::Tensor> PhaseCodec::looped_time(int n_frames, double period_frames) {
    PF_CHECK(n_frames > 0 && period_frames > 0, "looped_time needs frames > 0 and a period > 0");
    auto k        = (torch::arange(n_frames, torch::kFloat) / period_frames).unsqueeze(0);  // [1, T]
    auto periodic = torch::ones({1, n_frames}, torch::kBool);
    return {k, periodic};
}

}  // namespace phasefusion::phase
