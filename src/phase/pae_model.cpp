#include "phase/pae_model.h"

#include <cmath>

#include "phase/frequency_set.h"

namespace phasefusion::phase {
namespace {

namespace F = torch::nn::functional;

torch::nn::Conv1d conv(int in, int out, int kernel) {
    // Replicate padding: zero padding made window ends worse than middles in the prototype.
    return torch::nn::Conv1d(
        torch::nn::Conv1dOptions(in, out, kernel).padding(kernel / 2).padding_mode(torch::kReplicate));
}

torch::nn::Sequential conv_stack(int in, int hidden, int out, int kernel) {
    torch::nn::Sequential s;
    s->push_back(conv(in, hidden, kernel));
    s->push_back(torch::nn::ELU());
    s->push_back(conv(hidden, hidden, kernel));
    s->push_back(torch::nn::ELU());
    s->push_back(conv(hidden, hidden, kernel));
    s->push_back(torch::nn::ELU());
    s->push_back(conv(hidden, out, kernel));
    return s;
}

constexpr double kTwoPi = 2.0 * M_PI;

}  // namespace

PeriodicPAEImpl::PeriodicPAEImpl(const PAEConfig& config, int feature_dim) : config_(config) {
    std::vector<int> f = make_frequency_set({config.n_phases, config.max_frequency});
    std::vector<float> ff(f.begin(), f.end());
    frequencies_ = register_buffer("frequencies", torch::tensor(ff));
    input_conv_  = register_module("input_conv", conv(feature_dim, config.encoder_channels, 3));
    const int H  = config.encoder_hidden;
    torch::nn::Sequential mlp;
    for (int layer = 0; layer < 3; ++layer) {
        mlp->push_back(
            torch::nn::Linear(layer == 0 ? config.encoder_channels * config.encoder_frames : H, H));
        mlp->push_back(torch::nn::ELU());
        if (config.encoder_dropout > 0) mlp->push_back(torch::nn::Dropout(config.encoder_dropout));
    }
    mlp->push_back(torch::nn::Linear(H, 4 * config.n_phases));
    mlp_     = register_module("mlp", mlp);
    decoder_ = register_module("decoder", conv_stack(config.signal_channels(), config.decoder_channels,
                                                     feature_dim, config.decoder_kernel));
}

PhaseParamsTensor PeriodicPAEImpl::encode(const torch::Tensor& x) {
    auto h   = F::elu(input_conv_->forward(x)).flatten(1);               // [B, C_e * L]
    auto out = mlp_->forward(h).view({x.size(0), 4, config_.n_phases});  // [B, 4, M]
    PhaseParamsTensor p;
    p.amplitude = F::softplus(out.select(1, 0));
    p.phase     = torch::atan2(out.select(1, 1), out.select(1, 2)) / kTwoPi;
    p.offset    = out.select(1, 3);
    return p;
}

torch::Tensor PeriodicPAEImpl::signal(const PhaseParamsTensor& p, const torch::Tensor& k,
                                      const torch::Tensor& periodic) {
    auto a = p.amplitude.unsqueeze(-1), ph = p.phase.unsqueeze(-1), o = p.offset.unsqueeze(-1);  // [B, M, 1]
    auto kk  = k.unsqueeze(1);                                                                   // [B, 1, T]
    auto arg = kTwoPi * (frequencies_.view({1, -1, 1}) * kk + ph);                               // [B, M, T]
    auto per = periodic.unsqueeze(1);
    auto sin_ =
        torch::where(per, a * torch::sin(arg) + o, kk * (a * torch::sin(kTwoPi * ph) + o));  // eq. 2, 3
    if (config_.sin_only) return sin_;
    auto cos_ = torch::where(per, a * torch::cos(arg) + o, kk * (a * torch::cos(kTwoPi * ph) + o));
    return torch::stack({sin_, cos_}, 2).flatten(1, 2);  // [B, 2M, T]: sin, cos of phase 0, then 1, ...
}

torch::Tensor PeriodicPAEImpl::decode(const torch::Tensor& s) {
    return decoder_->forward(s).transpose(1, 2);
}

torch::Tensor PeriodicPAEImpl::reconstruct(const PAEBatch& b) {
    return decode(signal(encode(b.encoder_input), b.k, b.periodic));
}

DeepPhaseAEImpl::DeepPhaseAEImpl(const PAEConfig& config, int feature_dim) : config_(config) {
    const int P = config.deepphase_phases, K = config.deepphase_kernel, H = config.decoder_channels;
    torch::nn::Sequential enc;
    enc->push_back(conv(feature_dim, H, K));
    enc->push_back(torch::nn::ELU());
    enc->push_back(conv(H, P, K));
    encoder_ = register_module("encoder", enc);
    phase_   = register_module("phase", torch::nn::Linear(config.window_frames, 2));
    decoder_ = register_module("decoder", conv_stack(P, H, feature_dim, K));
}

torch::Tensor DeepPhaseAEImpl::reconstruct(const PAEBatch& b) {
    const int64_t N = config_.window_frames, B = b.features.size(0), T = b.features.size(1);
    // Pad every window to N frames by repeating its last real frame (the FFT needs one length):
    // frame t of window b reads frame min(t, length_b - 1).
    std::vector<int64_t> last(b.lengths.begin(), b.lengths.end());
    auto idx    = torch::minimum(torch::arange(N, torch::kLong).view({1, -1}),
                                 torch::tensor(last, torch::kLong).view({-1, 1}) - 1);  // [B, N]
    auto padded = b.features;
    if (T < N)
        padded = F::pad(padded.transpose(1, 2), F::PadFuncOptions({0, N - T}).mode(torch::kReplicate))
                     .transpose(1, 2);                                                            // [B, N, D]
    auto x = padded.gather(1, idx.unsqueeze(-1).expand({B, N, padded.size(2)})).transpose(1, 2);  // [B, D, N]
    auto z = encoder_->forward(x);                                                                // [B, P, N]
    auto spec  = torch::fft::rfft(z, c10::nullopt, -1);                        // [B, P, N/2 + 1]
    auto power = spec.abs().pow(2).index({"...", torch::indexing::Slice(1)});  // without DC
    auto bins  = torch::arange(1, power.size(-1) + 1, z.options());
    auto freq  = (power * bins).sum(-1) / (power.sum(-1) + 1e-8);               // cycles per window [B, P]
    auto amp   = 2.0 * torch::sqrt(power.sum(-1)) / static_cast<double>(N);     // [B, P]
    auto off   = torch::real(spec.index({"...", 0})) / static_cast<double>(N);  // [B, P]
    auto v     = phase_->forward(z);                                            // [B, P, 2]
    auto shift = torch::atan2(v.select(-1, 1), v.select(-1, 0)) / kTwoPi;       // [B, P]
    auto t     = torch::arange(N, z.options()).view({1, 1, -1}) / static_cast<double>(N);
    auto s     = amp.unsqueeze(-1) * torch::sin(kTwoPi * (freq.unsqueeze(-1) * t - shift.unsqueeze(-1))) +
             off.unsqueeze(-1);                     // [B, P, N]
    auto y = decoder_->forward(s).transpose(1, 2);  // [B, N, D]
    return y.index({torch::indexing::Slice(), torch::indexing::Slice(0, T)});
}

std::shared_ptr<MotionAutoencoderImpl> make_autoencoder(const PAEConfig& config, int feature_dim) {
    if (config.kind == PAEKind::DeepPhase) return std::make_shared<DeepPhaseAEImpl>(config, feature_dim);
    return std::make_shared<PeriodicPAEImpl>(config, feature_dim);
}

}  // namespace phasefusion::phase
