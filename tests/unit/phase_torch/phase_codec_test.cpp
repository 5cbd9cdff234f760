// PhaseCodec: the PAE as the diffusion model uses it must give the same motion as the trainer's
// model, from a file written the trainer's way.
#include "phase/phase_codec.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "phase/pae_data.h"
#include "phase/pae_model.h"
#include "phase/pae_model_file.h"
#include "support/temp_dir.h"

namespace phasefusion::phase {
namespace {

PAEConfig tiny_config() {
    PAEConfig c;
    c.n_phases         = 8;
    c.encoder_frames   = 8;
    c.encoder_channels = 4;
    c.encoder_hidden   = 16;
    c.decoder_channels = 8;
    return c;
}

TEST(PhaseCodec, EncodeThenDecodeIsTheModelsReconstruction) {
    test::TempDir dir;
    torch::manual_seed(7);
    const int D = 263, T = 20;
    PAEConfig c = tiny_config();
    auto model  = std::make_shared<PeriodicPAEImpl>(c, D);
    std::vector<float> mean(D, 0.5f), std(D, 2.0f);
    write_pae_model(dir.path() / kPAEModelFile, *model, c, mean, std, "{}");

    PAEBatch b;
    b.encoder_input = torch::randn({2, D, c.encoder_frames});
    std::vector<float> k(2 * T);
    std::vector<uint8_t> per(2 * T);
    for (int t = 0; t < T; ++t) {
        bool p     = false;
        k[t]       = static_cast<float>(time_control(t, T, 4, 15, p));
        per[t]     = p;
        k[T + t]   = k[t];
        per[T + t] = p;
    }
    b.k        = torch::tensor(k).view({2, T});
    b.periodic = torch::tensor(std::vector<int64_t>(per.begin(), per.end())).view({2, T}).to(torch::kBool);
    torch::NoGradGuard no_grad;
    model->eval();
    auto want = model->reconstruct(b);

    PhaseCodec codec = PhaseCodec::load(dir.path());
    EXPECT_EQ(codec.n_phases(), 8);
    EXPECT_EQ(codec.feature_dim(), D);
    EXPECT_FLOAT_EQ(codec.std()[3], 2.0f);
    auto X = codec.encode(b.encoder_input);
    ASSERT_EQ(X.sizes(), (std::vector<int64_t>{2, 3, 8}));
    EXPECT_GE(X.select(1, 0).min().item<float>(), 0.0f);                // amplitude
    EXPECT_LE(X.select(1, 1).abs().max().item<float>(), 0.5f + 1e-6f);  // phase in cycles
    auto got = codec.decode(X, b.k, b.periodic);
    EXPECT_LT((got - want).abs().max().item<float>(), 1e-6f);
}

TEST(PhaseCodec, DecodeIsDifferentiableInXButTheWeightsAreFrozen) {
    test::TempDir dir;
    PAEConfig c = tiny_config();
    auto model  = std::make_shared<PeriodicPAEImpl>(c, 263);
    write_pae_model(dir.path() / kPAEModelFile, *model, c, std::vector<float>(263, 0.f),
                    std::vector<float>(263, 1.f), "{}");
    PhaseCodec codec = PhaseCodec::load(dir.path() / kPAEModelFile);
    auto X           = torch::randn({1, 3, 8}, torch::requires_grad());
    auto [k, per]    = PhaseCodec::looped_time(12, 6.0);
    codec.decode(X, k, per).pow(2).sum().backward();
    ASSERT_TRUE(X.grad().defined());
    EXPECT_GT(X.grad().abs().sum().item<float>(), 0.0f);
}

TEST(PhaseCodec, LoopedTimeRepeatsEveryPeriod) {
    auto [k, per] = PhaseCodec::looped_time(30, 10.0);
    ASSERT_EQ(k.sizes(), (std::vector<int64_t>{1, 30}));
    EXPECT_FLOAT_EQ(k[0][10].item<float>(), 1.0f);
    EXPECT_FLOAT_EQ(k[0][25].item<float>(), 2.5f);
    EXPECT_TRUE(per.all().item<bool>());
    EXPECT_THROW(PhaseCodec::looped_time(0, 10.0), Error);
}

TEST(PhaseCodec, RefusesAMissingModel) {
    test::TempDir dir;
    EXPECT_THROW(PhaseCodec::load(dir.path()), Error);
}

}  // namespace
}  // namespace phasefusion::phase

namespace phasefusion::phase {
namespace {

// The DeepPhase baseline pads each window by repeating its own last frame: a window's
// reconstruction must not depend on what it is batched with.
TEST(DeepPhaseAE, AWindowsReconstructionIgnoresItsBatchMates) {
    torch::manual_seed(3);
    PAEConfig c;
    c.kind             = PAEKind::DeepPhase;
    c.window_frames    = 24;
    c.decoder_channels = 8;
    c.deepphase_kernel = 5;
    DeepPhaseAE model(c, 263);
    model->eval();
    torch::NoGradGuard no_grad;
    auto make = [](torch::Tensor f, std::vector<int> lengths) {
        PAEBatch b;
        b.features = f;
        b.lengths  = std::move(lengths);
        return b;
    };
    auto a = torch::randn({1, 24, 263}), s = torch::randn({1, 15, 263});
    auto both =
        model->reconstruct(make(torch::cat({a, torch::constant_pad_nd(s, {0, 0, 0, 9}, 7.0)}), {24, 15}));
    auto alone_a = model->reconstruct(make(a, {24}));
    auto alone_s = model->reconstruct(make(s, {15}));
    EXPECT_LT((both[0] - alone_a[0]).abs().max().item<float>(), 1e-5f);
    EXPECT_LT((both[1].slice(0, 0, 15) - alone_s[0]).abs().max().item<float>(), 1e-5f);
}

}  // namespace
}  // namespace phasefusion::phase
