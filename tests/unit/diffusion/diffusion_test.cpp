// The diffusion layer per component (STYLE.md G): schedule coefficients against golden values and
// identities, q_sample statistics, sampler invariants with closed-form predictors (DDIM with eta 1
// over every step is DDPM; a perfect X^0 predictor lands on X^0), guidance identities, the
// denoiser's null conditions, seeds, the latent mapping and the model bundle round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "diffusion/denoiser.h"
#include "diffusion/diffusion_config.h"
#include "diffusion/diffusion_model.h"
#include "diffusion/guidance.h"
#include "diffusion/noise_schedule.h"
#include "diffusion/phase_latent.h"
#include "diffusion/samplers.h"
#include "support/temp_dir.h"
#include "text/word_vocabulary.h"

namespace phasefusion::diffusion {
namespace {

// Golden values computed in double precision with improved-diffusion's formulas (python3).
TEST(NoiseSchedule, CosineMatchesTheClosedForm) {
    NoiseSchedule s(ScheduleKind::Cosine, 1000);
    EXPECT_NEAR(cosine_alpha_bar(0.5), 0.49376684270229254, 1e-15);
    EXPECT_NEAR(s.alphas_cumprod()[0], 0.999958715775178, 1e-12);
    EXPECT_NEAR(s.alphas_cumprod()[499], 0.4938435904406382, 1e-12);
    // Without the 0.999 clip the product telescopes: alpha_bar_n = f((n + 1) / N) / f(0).
    EXPECT_NEAR(s.alphas_cumprod()[699], cosine_alpha_bar(0.7) / cosine_alpha_bar(0), 1e-12);
    EXPECT_LT(s.alphas_cumprod()[999], 1e-8);
    EXPECT_DOUBLE_EQ(s.betas()[999], 0.999);  // the clip
}

TEST(NoiseSchedule, LinearEndpoints) {
    NoiseSchedule s(ScheduleKind::Linear, 1000);
    EXPECT_NEAR(s.betas()[0], 1e-4, 1e-15);
    EXPECT_NEAR(s.betas()[999], 0.02, 1e-15);
    EXPECT_NEAR(s.alphas_cumprod()[999], 4.0358297653756754e-05, 1e-12);
    NoiseSchedule half(ScheduleKind::Linear, 500);  // scaled by 1000 / N
    EXPECT_NEAR(half.betas()[0], 2e-4, 1e-15);
    EXPECT_NEAR(half.betas()[499], 0.04, 1e-15);
}

TEST(NoiseSchedule, MonotoneAndPosteriorIdentities) {
    for (auto kind : {ScheduleKind::Linear, ScheduleKind::Cosine}) {
        NoiseSchedule s(kind, 1000);
        for (int n = 0; n < s.n_steps(); ++n) {
            const double ab = s.alphas_cumprod()[n];
            ASSERT_GT(ab, 0);
            ASSERT_LT(ab, 1);
            if (n > 0) {
                ASSERT_LT(ab, s.alphas_cumprod()[n - 1]) << n;
            }
            EXPECT_DOUBLE_EQ(s.alphas_cumprod_prev()[n], n == 0 ? 1.0 : s.alphas_cumprod()[n - 1]);
            // A noiseless x_n = sqrt(ab) x0 has posterior mean sqrt(ab_prev) x0.
            EXPECT_NEAR(s.posterior_mean_coef1()[n] + s.posterior_mean_coef2()[n] * std::sqrt(ab),
                        std::sqrt(s.alphas_cumprod_prev()[n]), 1e-9)
                << n;
        }
        EXPECT_DOUBLE_EQ(s.posterior_variance()[0], 0.0);
        EXPECT_DOUBLE_EQ(s.posterior_log_variance_clipped()[0], std::log(s.posterior_variance()[1]));
    }
    EXPECT_THROW(NoiseSchedule(std::vector<double>{0.1, 1.0}), Error);
}

TEST(NoiseSchedule, QSampleHasTheForwardMarginal) {
    NoiseSchedule s(ScheduleKind::Cosine, 1000);
    torch::manual_seed(3);
    const int64_t K = 200000;
    auto x0         = torch::full({K, 1}, 0.7f);
    auto n          = torch::full({K}, 300, torch::kLong);
    auto x          = s.q_sample(x0, n, torch::randn({K, 1}));
    const double ab = s.alphas_cumprod()[300];
    EXPECT_NEAR(x.mean().item<double>(), std::sqrt(ab) * 0.7, 0.01);
    EXPECT_NEAR(x.var().item<double>(), 1 - ab, 0.01);
    // n = 0 keeps almost all of x0.
    auto x_first = s.q_sample(x0.slice(0, 0, 4), torch::zeros({4}, torch::kLong), torch::zeros({4, 1}));
    EXPECT_NEAR(x_first[0][0].item<double>(), 0.7 * std::sqrt(s.alphas_cumprod()[0]), 1e-6);
}

Condition dummy_condition(int64_t B) {
    return {torch::zeros({B, 4}), torch::zeros({B, 5}), torch::ones({B}, torch::kBool),
            torch::ones({B}, torch::kBool)};
}

// A deterministic, nonlinear stand-in for the network.
torch::Tensor toy_x0(const torch::Tensor& x, const torch::Tensor& n, const Condition& c) {
    auto keep = c.keep_text.to(torch::kFloat).reshape({-1, 1, 1});
    return 0.5 * torch::tanh(x) + 1e-3 * n.to(torch::kFloat).reshape({-1, 1, 1}) + 0.25 * keep;
}

TEST(Samplers, DDIMWithEtaOneOverEveryStepIsDDPM) {
    NoiseSchedule s(ScheduleKind::Cosine, 50);
    SamplerOptions ddpm;
    ddpm.kind           = SamplerKind::DDPM;
    ddpm.seed           = 11;
    ddpm.guidance.mode  = GuidanceMode::Off;
    SamplerOptions ddim = ddpm;
    ddim.kind           = SamplerKind::DDIM;
    ddim.steps          = 50;
    ddim.eta            = 1.0;
    auto a              = sample(s, toy_x0, dummy_condition(3), {3, 3, 8}, ddpm);
    auto b              = sample(s, toy_x0, dummy_condition(3), {3, 3, 8}, ddim);
    EXPECT_TRUE(torch::allclose(a, b, 1e-4, 1e-5)) << (a - b).abs().max().item<double>();
    ddim.eta = 0;  // the invariant is not vacuous: eta 0 lands elsewhere
    auto c   = sample(s, toy_x0, dummy_condition(3), {3, 3, 8}, ddim);
    EXPECT_GT((a - c).abs().max().item<double>(), 1e-2);
}

TEST(Samplers, DDIMStepWithEtaOneHasThePosteriorMeanAndVariance) {
    NoiseSchedule s(ScheduleKind::Linear, 1000);
    torch::manual_seed(5);
    auto x_n = torch::randn({4, 3, 6}), x0 = torch::randn({4, 3, 6}), noise = torch::randn({4, 3, 6});
    for (int n : {1, 10, 500, 999}) {
        auto mean_ddpm = ddpm_step(s, x_n, x0, n, torch::zeros_like(noise));
        auto mean_ddim = ddim_step(s, x_n, x0, n, n - 1, 1.0, torch::zeros_like(noise));
        EXPECT_TRUE(torch::allclose(mean_ddpm, mean_ddim, 1e-4, 1e-5)) << n;
        auto spread_ddpm = ddpm_step(s, x_n, x0, n, noise) - mean_ddpm;
        auto spread_ddim = ddim_step(s, x_n, x0, n, n - 1, 1.0, noise) - mean_ddim;
        EXPECT_TRUE(torch::allclose(spread_ddpm, spread_ddim, 1e-4, 1e-6)) << n;
    }
}

TEST(Samplers, APerfectPredictorLandsOnX0) {
    torch::manual_seed(9);
    auto target  = torch::randn({2, 3, 16}) * 2;
    auto perfect = [&](const torch::Tensor& x, const torch::Tensor&, const Condition&) {
        return target.expand_as(x).clone();
    };
    NoiseSchedule s(ScheduleKind::Cosine, 1000);
    for (auto [kind, steps, eta] :
         {std::tuple{SamplerKind::DDIM, 50, 0.0}, std::tuple{SamplerKind::DDIM, 7, 0.5},
          std::tuple{SamplerKind::DDIM, 1000, 1.0}}) {
        SamplerOptions o;
        o.kind          = kind;
        o.steps         = steps;
        o.eta           = eta;
        o.guidance.mode = GuidanceMode::Off;
        auto x          = sample(s, perfect, dummy_condition(2), {2, 3, 16}, o);
        EXPECT_TRUE(torch::allclose(x, target, 1e-4, 1e-4)) << steps << " " << eta;
    }
    NoiseSchedule short_schedule(ScheduleKind::Linear, 100);
    SamplerOptions o;
    o.kind          = SamplerKind::DDPM;
    o.guidance.mode = GuidanceMode::Off;
    auto x          = sample(short_schedule, perfect, dummy_condition(2), {2, 3, 16}, o);
    EXPECT_TRUE(torch::allclose(x, target, 1e-4, 1e-4));
}

TEST(Samplers, TimestepsAreEvenAndEndAtZero) {
    EXPECT_EQ(ddim_timesteps(1000, 1), std::vector<int>{999});
    EXPECT_EQ(ddim_timesteps(10, 4), (std::vector<int>{9, 6, 3, 0}));
    auto all = ddim_timesteps(50, 50);
    ASSERT_EQ(all.size(), 50u);
    for (int i = 0; i < 50; ++i) EXPECT_EQ(all[i], 49 - i);
    EXPECT_THROW(ddim_timesteps(10, 11), Error);
}

TEST(Samplers, SameSeedSameBytesOtherSeedOtherSample) {
    NoiseSchedule s(ScheduleKind::Cosine, 100);
    SamplerOptions o;
    o.steps = 10;
    o.eta   = 0.3;
    o.seed  = 42;
    auto a  = sample(s, toy_x0, dummy_condition(2), {2, 3, 8}, o);
    auto b  = sample(s, toy_x0, dummy_condition(2), {2, 3, 8}, o);
    EXPECT_TRUE(torch::equal(a, b));
    o.seed = 43;
    EXPECT_FALSE(torch::equal(a, sample(s, toy_x0, dummy_condition(2), {2, 3, 8}, o)));
}

TEST(Guidance, ScaleOneIsTheConditionalPassAndScalesExtrapolate) {
    torch::manual_seed(1);
    auto x = torch::randn({3, 3, 8});
    auto n = torch::full({3}, 17, torch::kLong);
    auto c = dummy_condition(3);
    GuidanceOptions g;
    g.scale = 1.0;
    EXPECT_TRUE(torch::allclose(guided_x0(toy_x0, x, n, c, g), toy_x0(x, n, c), 1e-6, 1e-6));
    g.scale     = 3.0;
    auto cond   = toy_x0(x, n, c);
    auto uncond = toy_x0(x, n, c.without(true, true));
    EXPECT_TRUE(torch::allclose(guided_x0(toy_x0, x, n, c, g), uncond + 3.0 * (cond - uncond), 1e-6, 1e-6));
    // The toy predictor adds 0.25 for kept text, so guidance at 3 adds 0.75 over the unconditional.
    EXPECT_NEAR((guided_x0(toy_x0, x, n, c, g) - uncond).mean().item<double>(), 0.75, 1e-5);
}

DiffusionConfig tiny_config() {
    DiffusionConfig c;
    c.d_model         = 32;
    c.n_layers        = 2;
    c.n_heads         = 4;
    c.ff_dim          = 64;
    c.text_dim        = 16;
    c.text_heads      = 4;
    c.text_ff_dim     = 32;
    c.diffusion_steps = 100;
    return c;
}

TEST(Guidance, BatchedAndSeparatePassesAgreeOnTheDenoiser) {
    torch::manual_seed(2);
    auto c = tiny_config();
    Denoiser d(c, 12, 16, 10);
    d->eval();
    X0Predictor predict = [&](const torch::Tensor& x, const torch::Tensor& n, const Condition& cond) {
        torch::NoGradGuard ng;
        return d->forward(x, n, cond);
    };
    Condition cond{torch::randn({4, 16}), torch::randn({4, 10}), torch::ones({4}, torch::kBool),
                   torch::ones({4}, torch::kBool)};
    auto x = torch::randn({4, 3, 12});
    auto n = torch::tensor(std::vector<int64_t>{0, 5, 50, 99});
    GuidanceOptions batched, separate;
    separate.mode = GuidanceMode::Separate;
    EXPECT_TRUE(torch::allclose(guided_x0(predict, x, n, cond, batched),
                                guided_x0(predict, x, n, cond, separate), 1e-5, 1e-5));
    NoiseSchedule s(c.schedule, c.diffusion_steps);
    SamplerOptions o;
    o.steps         = 8;
    o.seed          = 4;
    auto a          = sample(s, predict, cond, {4, 3, 12}, o);
    o.guidance.mode = GuidanceMode::Separate;
    auto b          = sample(s, predict, cond, {4, 3, 12}, o);
    EXPECT_TRUE(torch::allclose(a, b, 1e-4, 1e-4)) << (a - b).abs().max().item<double>();
}

TEST(Denoiser, NullConditionsIgnoreTheirInputs) {
    torch::manual_seed(3);
    auto c = tiny_config();
    Denoiser d(c, 12, 16, 10);
    d->eval();
    torch::NoGradGuard ng;
    auto x = torch::randn({2, 3, 12});
    auto n = torch::tensor(std::vector<int64_t>{3, 70});
    Condition a{torch::randn({2, 16}), torch::randn({2, 10}), torch::zeros({2}, torch::kBool),
                torch::zeros({2}, torch::kBool)};
    Condition b{torch::randn({2, 16}) * 5, torch::randn({2, 10}) * 5, a.keep_text, a.keep_pose};
    EXPECT_TRUE(torch::allclose(d->forward(x, n, a), d->forward(x, n, b), 1e-6, 1e-6));
    a.keep_text = torch::ones({2}, torch::kBool);  // kept text matters
    b.keep_text = a.keep_text;
    EXPECT_FALSE(torch::allclose(d->forward(x, n, a), d->forward(x, n, b), 1e-4, 1e-4));
    EXPECT_EQ(d->forward(x, n, a).sizes(), (std::vector<int64_t>{2, 3, 12}));
}

// The start pose is a real input: a kept pose changes the prediction, and which pose it is matters
// (a dropped one is ignored, as above).
TEST(Denoiser, KeptPoseChangesTheOutput) {
    torch::manual_seed(5);
    auto c = tiny_config();
    Denoiser d(c, 12, 16, 10);
    d->eval();
    torch::NoGradGuard ng;
    auto x    = torch::randn({2, 3, 12});
    auto n    = torch::tensor(std::vector<int64_t>{3, 70});
    auto text = torch::randn({2, 16});
    Condition dropped{text, torch::randn({2, 10}), torch::ones({2}, torch::kBool),
                      torch::zeros({2}, torch::kBool)};
    Condition kept       = dropped;
    kept.keep_pose       = torch::ones({2}, torch::kBool);
    Condition other      = kept;
    other.pose           = kept.pose + 1.0;
    const auto y_dropped = d->forward(x, n, dropped), y_kept = d->forward(x, n, kept),
               y_other = d->forward(x, n, other);
    // Outputs are O(1); a pose that reaches the network moves them by far more than float rounding.
    EXPECT_GT((y_kept - y_dropped).abs().max().item<double>(), 1e-3);
    EXPECT_GT((y_kept - y_other).abs().max().item<double>(), 1e-3);
}

// Compositional guidance (pose_scale): pose_scale = scale is the paper's two-pass formula, and a row
// without a pose gets the two-pass formula whatever pose_scale says.
TEST(Guidance, PoseScaleEqualToScaleIsThePaperFormula) {
    torch::manual_seed(6);
    auto c = tiny_config();
    Denoiser d(c, 12, 16, 10);
    d->eval();
    X0Predictor predict = [&](const torch::Tensor& x, const torch::Tensor& n, const Condition& cond) {
        torch::NoGradGuard ng;
        return d->forward(x, n, cond);
    };
    Condition cond{torch::randn({3, 16}), torch::randn({3, 10}), torch::ones({3}, torch::kBool),
                   torch::tensor(std::vector<uint8_t>{1, 1, 0}).to(torch::kBool)};
    auto x = torch::randn({3, 3, 12});
    auto n = torch::tensor(std::vector<int64_t>{2, 40, 90});
    GuidanceOptions paper, same, weak;
    same.pose_scale = paper.scale;
    weak.pose_scale = 0.5;
    const auto a = guided_x0(predict, x, n, cond, paper), b = guided_x0(predict, x, n, cond, same);
    EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-5)) << (a - b).abs().max().item<double>();
    const auto w = guided_x0(predict, x, n, cond, weak);
    EXPECT_GT((w.slice(0, 0, 2) - a.slice(0, 0, 2)).abs().max().item<double>(), 1e-3);  // posed rows move
    EXPECT_TRUE(
        torch::allclose(w.slice(0, 2, 3), a.slice(0, 2, 3), 1e-5, 1e-5));  // the pose-free row does not
    GuidanceOptions separate = weak;
    separate.mode            = GuidanceMode::Separate;
    EXPECT_TRUE(torch::allclose(w, guided_x0(predict, x, n, cond, separate), 1e-5, 1e-5));
}

TEST(PhaseLatent, CartesianRoundTripKeepsAmplitudeAndPhaseModuloOne) {
    torch::manual_seed(4);
    auto a = torch::rand({5, 7}) + 0.1, p = torch::rand({5, 7}) * 3 - 1.5, o = torch::randn({5, 7});
    auto X = torch::stack({a, p, o}, 1);
    auto Y = from_cartesian(to_cartesian(X));
    EXPECT_TRUE(torch::allclose(Y.select(1, 0), a, 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(Y.select(1, 2), o));
    auto dp = Y.select(1, 1) - p;
    EXPECT_LT((dp - torch::round(dp)).abs().max().item<double>(), 1e-5);
    EXPECT_LE(Y.select(1, 1).abs().max().item<double>(), 0.5 + 1e-6);
    auto stats = LatentStats::from_samples(to_cartesian(X));
    EXPECT_TRUE(torch::allclose(stats.denormalize(stats.normalize(X)), X, 1e-5, 1e-5));
    EXPECT_NEAR(stats.normalize(to_cartesian(X)).std(0, false).mean().item<double>(), 1.0, 1e-4);
}

TEST(DiffusionConfig, JsonRoundTripAndStrictKeys) {
    auto c     = DiffusionConfig::paper();
    c.schedule = ScheduleKind::Linear;
    auto back  = DiffusionConfig::from_json(c.to_json(), "c.json");
    EXPECT_EQ(back.to_json(), c.to_json());
    EXPECT_EQ(back.d_model, 512);
    EXPECT_EQ(back.n_layers, 8);
    try {
        DiffusionConfig::from_json(R"({"d_modle": 3})", "c.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.where().field, "d_modle");
    }
    EXPECT_THROW(DiffusionConfig::from_json(R"({"n_heads": 3})", "c.json"), Error);  // 256 % 3
    EXPECT_THROW(DiffusionConfig::from_json(R"({"steps": 1e10})", "c.json"), Error);
}

TEST(DiffusionModel, BundleRoundTripGivesTheSameSamples) {
    test::TempDir dir;
    torch::manual_seed(6);
    auto vocab   = text::WordVocabulary::from_captions({"a person walks", "a person runs fast"}).serialize();
    auto m       = make_diffusion_model(tiny_config(), 12, 10, vocab);
    m.stats.mean = torch::randn({3, 12});
    m.stats.std  = torch::rand({3, 12}) + 0.5;
    m.period_frames = 33;
    write_diffusion_model(dir / "d.pfb", m);
    auto back = load_diffusion_model(dir / "d.pfb");
    EXPECT_EQ(back.period_frames, 33);
    EXPECT_EQ(back.vocabulary, vocab);
    SamplerOptions o;
    o.steps = 5;
    o.seed  = 8;
    auto a  = m.sample_phase_params({"a person walks"}, {}, o);
    auto b  = back.sample_phase_params({"a person walks"}, {}, o);
    EXPECT_TRUE(torch::equal(a, b));
    EXPECT_EQ(a.sizes(), (std::vector<int64_t>{1, 3, 12}));
    EXPECT_GE(a.select(1, 0).min().item<double>(), 0.0);  // amplitudes
}

}  // namespace
}  // namespace phasefusion::diffusion
