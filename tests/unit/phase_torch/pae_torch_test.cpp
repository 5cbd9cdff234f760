// The torch side of the PAE against the torch-free references: recover_from_ric, the phase
// signal (eq. 2, 3), time control, and the config's JSON round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "io/motion_npy.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"
#include "phase/frequency_set.h"
#include "phase/pae_config.h"
#include "phase/pae_data.h"
#include "phase/pae_model.h"
#include "phase/phase_signal.h"
#include "phase/torch_hml.h"
#include "support/shared_data.h"

namespace phasefusion::phase {
namespace {

TEST(TorchHml, RecoverMatchesTheReferenceOnTheOfficialClip) {
    auto feats =
        io::read_features_npy(test::shared_path("golden/hml3d/official_012314_new_joint_vecs.npy"), 263);
    auto want = motion::recover_from_ric(feats, 22);
    auto f =
        torch::from_blob(feats.values.data(), {1, feats.n_frames, 263}, torch::kFloat).to(torch::kDouble);
    auto got = recover_from_ric_torch(f, motion::HmlLayout(22)).contiguous();
    ASSERT_EQ(got.sizes(), (std::vector<int64_t>{1, feats.n_frames, 22, 3}));
    const double* g = got.data_ptr<double>();
    double worst    = 0;
    for (size_t i = 0; i < want.xyz.size(); ++i) worst = std::max(worst, std::abs(g[i] - want.xyz[i]));
    EXPECT_LT(worst, 1e-9);
}

TEST(TorchHml, RootRelativeJointsPutTheRootAtTheOrigin) {
    auto f   = torch::randn({2, 5, 263}, torch::kDouble);
    auto rel = root_relative_joints(f, motion::HmlLayout(22));
    EXPECT_EQ(rel.index({torch::indexing::Slice(), torch::indexing::Slice(), 0}).abs().max().item<double>(),
              0.0);
    // Joint 1's y is its ric height minus the root height.
    double want = f[1][3][4 + 1].item<double>() - f[1][3][3].item<double>();
    EXPECT_DOUBLE_EQ(rel[1][3][1][1].item<double>(), want);
}

TEST(TorchHml, MpjpeAgainstHandComputedValues) {
    // Standing still at the origin, root 1 m up. Frame 0: joint 3 (ric entry 2) off by (0.3, 0.4, 0),
    // a 3-4-5 triangle: 0.5 m on one of 22 joints. Frame 1: every non-root joint off by 0.22 m in z
    // (21 of 22 joints). And b's root moves 0.5 m in x between frames 0 and 1 (velocity of frame 0),
    // which only the global error sees.
    const motion::HmlLayout L(22);
    auto a = torch::zeros({1, 2, 263}, torch::kDouble);
    a.index_put_({0, torch::indexing::Slice(), L.root_y.begin}, 1.0);
    auto b                           = a.clone();
    b[0][0][L.ric.begin + 2 * 3 + 0] = 0.3;
    b[0][0][L.ric.begin + 2 * 3 + 1] = 0.4;
    for (int j = 0; j < 21; ++j) b[0][1][L.ric.begin + 3 * j + 2] = 0.22;
    b[0][0][L.root_linear_velocity.begin] = 0.5;
    auto rel                              = mpjpe_per_frame(a, b, L, JointFrame::RootRelative);
    ASSERT_EQ(rel.sizes(), (torch::IntArrayRef{1, 2}));
    EXPECT_NEAR(rel[0][0].item<double>(), 0.5 / 22, 1e-12);
    EXPECT_NEAR(rel[0][1].item<double>(), 21 * 0.22 / 22, 1e-12);
    auto glob = mpjpe_per_frame(a, b, L, JointFrame::Global);
    EXPECT_NEAR(glob[0][0].item<double>(), 0.5 / 22, 1e-12);
    EXPECT_NEAR(glob[0][1].item<double>(), (0.5 + 21 * std::hypot(0.5, 0.22)) / 22, 1e-12);
}

TEST(PeriodicPAE, SignalMatchesTheReferenceEvaluation) {
    for (bool sin_only : {false, true}) {
        PAEConfig c;
        c.n_phases       = 12;
        c.sin_only       = sin_only;
        c.encoder_hidden = 8;
        PeriodicPAE model(c, 263);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(-1, 1);
        PhaseParams ref;
        for (int i = 0; i < c.n_phases; ++i) {
            ref.amplitude.push_back(std::abs(u(rng)));
            ref.phase.push_back(u(rng));
            ref.offset.push_back(u(rng));
        }
        const int T = 40, ts = 7, te = 31;
        std::vector<float> k(T);
        std::vector<uint8_t> per(T);
        for (int t = 0; t < T; ++t) {
            bool p = false;
            k[t]   = static_cast<float>(time_control(t, T, ts, te, p));
            per[t] = p;
        }
        PhaseParamsTensor p;
        auto to_t = [](const std::vector<double>& v) {
            return torch::tensor(std::vector<float>(v.begin(), v.end())).unsqueeze(0);
        };
        p.amplitude = to_t(ref.amplitude);
        p.phase     = to_t(ref.phase);
        p.offset    = to_t(ref.offset);
        auto s      = model->signal(p, torch::tensor(k).unsqueeze(0),
                                    torch::from_blob(per.data(), {1, T}, torch::kUInt8).to(torch::kBool));
        auto want   = evaluate_phase_signal(ref, make_frequency_set({c.n_phases, c.max_frequency}), T, ts, te,
                                          sin_only ? SignalChannels::SinOnly : SignalChannels::SinCos);
        const int C = c.signal_channels();
        ASSERT_EQ(s.sizes(), (std::vector<int64_t>{1, C, T}));
        double worst = 0;
        for (int t = 0; t < T; ++t)
            for (int ch = 0; ch < C; ++ch)
                worst = std::max(worst, std::abs(s[0][ch][t].item<double>() - want[t * C + ch]));
        EXPECT_LT(worst, 2e-5) << (sin_only ? "sin only" : "sin+cos");
    }
}

TEST(PeriodicPAE, TimeControlMatchesPhaseTimeK) {
    const int T = 50, ts = 10, te = 35;
    for (int t = 0; t < T; ++t) {
        bool periodic = false;
        double k      = time_control(t, T, ts, te, periodic);
        PhaseTime ref = phase_time_k(t, T, ts, te);
        EXPECT_NEAR(k, ref.k, 1e-12) << t;
        if (t > ts && t < te) {
            EXPECT_TRUE(periodic);
        }
        if (t < ts || t > te) {
            EXPECT_FALSE(periodic);
        }
    }
}

TEST(PeriodicPAE, ReconstructShapesAndAmplitudeIsNonNegative) {
    PAEConfig c;
    c.n_phases = 16, c.encoder_hidden = 32, c.decoder_channels = 16, c.encoder_frames = 8;
    PeriodicPAE model(c, 263);
    auto p = model->encode(torch::randn({3, 263, 8}));
    EXPECT_EQ(p.amplitude.sizes(), (std::vector<int64_t>{3, 16}));
    EXPECT_GE(p.amplitude.min().item<double>(), 0.0);
    EXPECT_LE(p.phase.abs().max().item<double>(), 0.5 + 1e-6);
}

TEST(PeriodicPAE, EncoderDropoutActsOnlyInTrainingAndLeavesTheOldLayoutWithoutIt) {
    PAEConfig c;
    c.n_phases = 16, c.encoder_hidden = 64, c.decoder_channels = 16, c.encoder_frames = 8;
    auto names = [&](const PAEConfig& config) {
        std::vector<std::string> n;
        for (const auto& p : PeriodicPAE(config, 263)->named_parameters()) n.push_back(p.key());
        return n;
    };
    // Model files written before encoder_dropout existed name the MLP's Linear layers 0, 2, 4, 6.
    const std::vector<std::string> plain = names(c);
    for (const char* layer : {"mlp.0.weight", "mlp.2.weight", "mlp.4.weight", "mlp.6.weight"})
        EXPECT_NE(std::find(plain.begin(), plain.end(), layer), plain.end()) << layer;
    c.encoder_dropout = 0.5;
    EXPECT_EQ(names(c).size(), plain.size());
    torch::manual_seed(7);
    PeriodicPAE model(c, 263);
    auto x = torch::randn({2, 263, 8});
    model->train();
    auto a = model->encode(x).offset, b = model->encode(x).offset;
    EXPECT_FALSE(torch::equal(a, b));
    model->eval();
    EXPECT_TRUE(torch::equal(model->encode(x).offset, model->encode(x).offset));
    EXPECT_THROW(PAEConfig::from_json(R"({"encoder_dropout": 1.0})", "c.json"), Error);
}

TEST(PAEConfig, JsonRoundTripAndStrictKeys) {
    PAEConfig c;
    c.kind               = PAEKind::DeepPhase;
    c.n_phases           = 256;
    c.lambda_global      = 0.5;
    c.segments.pool_size = 4;
    PAEConfig back       = PAEConfig::from_json(c.to_json(), "c.json");
    EXPECT_EQ(back.to_json(), c.to_json());
    EXPECT_EQ(back.kind, PAEKind::DeepPhase);
    EXPECT_EQ(back.segments.pool_size, 4);
    try {
        PAEConfig::from_json(R"({"n_phase": 3})", "c.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.where().field, "n_phase");
    }
    EXPECT_THROW(PAEConfig::from_json(R"({"n_phases": "many"})", "c.json"), Error);
    EXPECT_THROW(PAEConfig::from_json(R"({"decoder_kernel": 4})", "c.json"), Error);
    EXPECT_THROW(PAEConfig::from_json("[1]", "c.json"), Error);
    // Found by fuzz_config: each of these must be a clean BadInput, not an escape or UB.
    for (const char* bad : {R"({"fps": 1e999})", R"({"n_phases": 1e10})", R"({"n_phases": 4294967297})",
                            R"({"n_phases": 666666666666666666666666666666666666})", R"({"n_phases": true})",
                            R"({"n_phases": 7.9})", R"({"sin_only": 1})"}) {
        try {
            PAEConfig::from_json(bad, "c.json");
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput) << bad;
        }
    }
}

}  // namespace
}  // namespace phasefusion::phase
