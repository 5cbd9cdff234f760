// The torch-free runtime against libtorch, stage by stage, for the same model file, seed and
// request: text feature, timing head, one denoiser forward, the guided sample (two and three
// passes, DDIM and DDPM), the decoded features and the joints of a whole request. On a tiny model
// built here with random weights (F32, learned word embeddings) and on the bundled model (F16,
// frozen word vectors). Both samplers draw their noise from infer::NormalRng, so the same seed
// gives the same motion. Tolerances (max abs error): 1e-4 on network outputs and features of O(1),
// 1e-3 on sampled phase parameters (50 DDIM steps of float rounding), 1 mm on joints.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "diffusion/diffusion_model.h"
#include "diffusion/noise_schedule.h"
#include "infer/normal_rng.h"
#include "infer/phase_sampler.h"
#include "io/npy.h"
#include "model/infer_backend.h"
#include "model/model_file.h"
#include "model/sample_motion.h"
#include "model/text_to_motion.h"
#include "model/torch_backend.h"
#include "phase/pae_model.h"
#include "phase/pae_model_file.h"
#include "support/temp_dir.h"
#include "text/word_vocabulary.h"

namespace phasefusion::model {
namespace {

double max_abs(const std::vector<float>& a, const std::vector<float>& b) {
    EXPECT_EQ(a.size(), b.size());
    double e = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, std::abs(double(a[i]) - b[i]));
    return e;
}

// X [3, M]: amplitude and offset directly, the phase (cycles) on the circle.
double max_abs_params(const std::vector<float>& a, const std::vector<float>& b) {
    const size_t M = a.size() / 3;
    double e       = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        double d = std::abs(double(a[i]) - b[i]);
        if (i >= M && i < 2 * M) d = std::min(d, std::abs(1 - d));
        e = std::max(e, d);
    }
    return e;
}

std::filesystem::path make_tiny_model(const std::filesystem::path& dir) {
    torch::manual_seed(21);
    phase::PAEConfig pc;
    pc.n_phases         = 12;
    pc.max_frequency    = 6;
    pc.decoder_channels = 16;
    pc.encoder_hidden   = 16;
    pc.encoder_channels = 4;
    pc.encoder_frames   = 8;
    const int D         = 263;
    auto pae            = phase::make_autoencoder(pc, D);
    std::vector<float> mean(D), std(D);
    infer::NormalRng r(5);
    for (int i = 0; i < D; ++i) {
        mean[i] = 0.05f * r.next();
        std[i]  = 0.05f + 0.02f * std::abs(r.next());
    }
    phase::write_pae_model(dir / phase::kPAEModelFile, *pae, pc, mean, std, "{}");

    diffusion::DiffusionConfig c;
    c.d_model         = 32;
    c.n_layers        = 2;
    c.n_heads         = 4;
    c.ff_dim          = 64;
    c.text_dim        = 16;
    c.text_heads      = 4;
    c.text_ff_dim     = 32;
    c.diffusion_steps = 100;
    c.timing_head     = true;
    auto vocab = text::WordVocabulary::from_captions({"a person walks forward", "a person runs in a circle"});
    auto m     = diffusion::make_diffusion_model(c, 12, D, vocab.serialize());
    m.stats.mean    = torch::randn({3, 12}) * 0.1;
    m.stats.std     = torch::rand({3, 12}) + 0.5;
    m.motion_mean   = mean;
    m.motion_std    = std;
    m.period_frames = 30;
    diffusion::write_diffusion_model(dir / diffusion::kDiffusionModelFile, m);
    return dir;
}

struct Pair {
    std::unique_ptr<TorchBackend> ref;
    std::unique_ptr<InferBackend> inf;
};

Pair load_both(const std::filesystem::path& p) {
    return {TorchBackend::load(p), InferBackend::load(p)};
}

void expect_stages_agree(const Pair& b, const std::string& text, int steps) {
    b.ref->set_threads(1);
    b.inf->set_threads(1);
    // Text feature and timing head.
    const auto ft = b.ref->text_feature(text), fi = b.inf->text_feature(text);
    EXPECT_LT(max_abs(ft, fi), 1e-4) << "text feature";
    const auto tt = b.ref->predict_timing(text), ti = b.inf->predict_timing(text);
    EXPECT_NEAR(tt.period, ti.period, 1e-3 * std::max(1.0, tt.period));
    EXPECT_NEAR(tt.lead_in, ti.lead_in, 1e-3 * std::max(1.0, tt.lead_in));

    // One denoiser forward, three rows: conditional, text only, unconditional, at a late step.
    const auto& dm = b.ref->generator().model();
    const int M = dm.n_phases, P = dm.pose_dim, n = dm.config.diffusion_steps - 3;
    infer::NormalRng r(9);
    std::vector<float> x(3 * 3 * M), pose(P);
    r.fill(x.data(), x.size());
    r.fill(pose.data(), pose.size());
    diffusion::Condition cond;
    auto text_t =
        torch::from_blob(const_cast<float*>(ft.data()), {1, static_cast<int64_t>(ft.size())}).repeat({3, 1});
    cond.text      = text_t;
    cond.pose      = torch::from_blob(pose.data(), {1, P}).repeat({3, 1});
    cond.keep_text = torch::tensor(std::vector<uint8_t>{1, 1, 0}).to(torch::kBool);
    cond.keep_pose = torch::tensor(std::vector<uint8_t>{1, 0, 0}).to(torch::kBool);
    torch::NoGradGuard ng;
    auto out_t =
        dm.predictor()(torch::from_blob(x.data(), {3, 3, M}), torch::full({3}, n, torch::kLong), cond)
            .contiguous();
    const auto& den           = b.inf->model().denoiser();
    std::vector<float> tokens = den.condition_tokens(fi.data(), pose.data());
    auto t2 = den.condition_tokens(fi.data(), nullptr), t3 = den.condition_tokens(nullptr, nullptr);
    tokens.insert(tokens.end(), t2.begin(), t2.end());
    tokens.insert(tokens.end(), t3.begin(), t3.end());
    std::vector<float> out_i(x.size());
    den.forward(x.data(), 3, n, tokens.data(), out_i.data());
    EXPECT_LT(
        max_abs(std::vector<float>(out_t.data_ptr<float>(), out_t.data_ptr<float>() + out_t.numel()), out_i),
        1e-4)
        << "denoiser output";

    // Guided samples: two passes, three passes with a start pose, DDPM.
    infer::SamplingOptions o;
    o.steps    = steps;
    o.seed     = 17;
    o.guidance = 2.5;
    EXPECT_LT(
        max_abs_params(b.ref->sample_phase_params(text, {}, o), b.inf->sample_phase_params(text, {}, o)),
        1e-3)
        << "phase parameters, DDIM, 2 passes";
    std::vector<float> raw_pose(P);
    for (int i = 0; i < P; ++i) raw_pose[i] = dm.motion_mean[i] + dm.motion_std[i] * pose[i];
    o.pose_scale = 0.5;
    EXPECT_LT(max_abs_params(b.ref->sample_phase_params(text, raw_pose, o),
                             b.inf->sample_phase_params(text, raw_pose, o)),
              1e-3)
        << "phase parameters, DDIM, 3 passes";
    o.guidance = 1.0;
    EXPECT_LT(
        max_abs_params(b.ref->sample_phase_params(text, {}, o), b.inf->sample_phase_params(text, {}, o)),
        1e-3)
        << "phase parameters, DDIM, conditional only";
}

void expect_requests_agree(const std::filesystem::path& path, int steps) {
    auto a = TextToMotion::load_torch(path), b = TextToMotion::load(path);
    // Two segments (a join, a pose-conditioned second prompt, a blend) at 30 fps: every part of the
    // pipeline runs, on both runtimes.
    GenerateRequest q = GenerateRequest::single("a person walks forward", 90, 5);
    PromptSegment s2;
    s2.text     = "a person runs in a circle";
    s2.n_frames = 60;
    s2.seed     = 6;
    q.segments.push_back(s2);
    q.fps     = 30;
    q.steps   = steps;
    q.threads = 1;
    auto ma = a.generate(q), mb = b.generate(q);
    ASSERT_EQ(ma.features.values.size(), mb.features.values.size());
    double fe = 0, je = 0;
    for (size_t i = 0; i < ma.features.values.size(); ++i)
        fe = std::max(fe, double(std::abs(ma.features.values[i] - mb.features.values[i])));
    for (size_t i = 0; i < ma.joints.xyz.size(); ++i)
        je = std::max(je, std::abs(ma.joints.xyz[i] - mb.joints.xyz[i]));
    EXPECT_LT(fe, 1e-3) << "decoded features";
    EXPECT_LT(je * 1000, 1.0) << "joints, mm";
}

// infer/phase_sampler.h promises that its table and diffusion::NoiseSchedule agree to the last bit
// (the same double arithmetic in the same order), at every index of every table the samplers read.
TEST(InferExactness, ScheduleTablesAgreeBitForBit) {
    for (auto kind : {diffusion::ScheduleKind::Cosine, diffusion::ScheduleKind::Linear})
        for (int n : {1000, 100, 50}) {
            const auto t = infer::ScheduleTable::make(kind, n);
            const diffusion::NoiseSchedule s(kind, n);
            ASSERT_EQ(t.n_steps(), s.n_steps());
            for (int i = 0; i < n; ++i) {
                EXPECT_EQ(t.betas[i], s.betas()[i]) << i << " of " << n;
                EXPECT_EQ(t.alphas_cumprod[i], s.alphas_cumprod()[i]) << i << " of " << n;
                EXPECT_EQ(t.posterior_mean_coef1[i], s.posterior_mean_coef1()[i]) << i << " of " << n;
                EXPECT_EQ(t.posterior_mean_coef2[i], s.posterior_mean_coef2()[i]) << i << " of " << n;
                EXPECT_EQ(t.posterior_log_variance_clipped[i], s.posterior_log_variance_clipped()[i])
                    << i << " of " << n;
            }
        }
}

TEST(InferExactness, TinyModelBuiltHere) {
    test::TempDir dir;
    const auto p = make_tiny_model(dir.path());
    auto both    = load_both(p);
    expect_stages_agree(both, "a person walks forward", 20);
    infer::SamplingOptions o;
    o.ddpm = true;
    o.seed = 3;
    EXPECT_LT(max_abs_params(both.ref->sample_phase_params("a person runs", {}, o),
                             both.inf->sample_phase_params("a person runs", {}, o)),
              1e-3)
        << "phase parameters, DDPM";
    expect_requests_agree(p, 20);
}

// Golden joints (tests/fixtures/two_segment_30fps/README.md has the command that wrote them): a
// walk then a run at 30 fps, blended over 30 frames, seeds 5 and 6, 10 DDIM steps, no clean-up.
// Both backends must reproduce the file, not only each other. Tolerance 1e-4 m (0.1 mm) on every
// coordinate: on the machine that wrote the file the torch-free runtime is off by 1e-6 m (the file
// is float32) and libtorch by 5e-6 m; another CPU or BLAS rounds differently, while a wrong join,
// window, lattice or repetition moves joints by millimetres or more (pose guidance 0.49 instead of
// 0.5 moves one by 65 mm).
TEST(InferExactness, BundledModelMatchesGoldenJoints) {
    const auto golden_path =
        std::filesystem::path(PF_SOURCE_DIR) / "tests/fixtures/two_segment_30fps/joints.npy";
    ASSERT_TRUE(std::filesystem::exists(golden_path)) << "the golden joints are missing: " << golden_path;
    const auto golden = io::read_npy_shaped(golden_path, {420, 22, 3}, "golden joints");
    const auto p      = default_model_path();
    ASSERT_TRUE(std::filesystem::exists(p)) << "the bundled model is missing: " << p;
    GenerateRequest q = GenerateRequest::single("a person walks forward", 240, 5);
    q.segments.push_back(PromptSegment::of("a person runs in a circle", 180, 6));
    q.fps          = 30;
    q.blend_frames = 30;
    q.steps        = 10;
    q.threads      = 1;
    q.cleanup      = false;
    for (const bool torch_backend : {false, true}) {
        const char* name = torch_backend ? "libtorch" : "torch-free";
        auto gen         = torch_backend ? TextToMotion::load_torch(p) : TextToMotion::load(p);
        const auto m     = gen.generate(q);
        ASSERT_EQ(m.joints.n_frames, 420) << name;
        ASSERT_EQ(m.joints.xyz.size(), golden.values.size()) << name;
        ASSERT_EQ(m.segments.size(), 2u) << name;
        EXPECT_EQ(m.segments[1].start_frame, 240) << name;
        EXPECT_EQ(m.segments[1].blend_frames, 30) << name;
        double worst     = 0;
        size_t first_bad = golden.values.size();
        for (size_t i = 0; i < golden.values.size(); ++i) {
            const double e = std::abs(m.joints.xyz[i] - golden.values[i]);
            worst          = std::max(worst, e);
            if (e > 1e-4 && first_bad == golden.values.size()) first_bad = i;
        }
        std::cout << "[ golden ] " << name << ": max |joint - golden| = " << worst << " m\n";
        if (first_bad < golden.values.size()) {
            const size_t frame = first_bad / 66, joint = first_bad / 3 % 22, axis = first_bad % 3;
            ADD_FAILURE() << name << ": frame " << frame << ", joint " << joint << ", axis "
                          << "xyz"[axis] << ": " << m.joints.xyz[first_bad] << " vs golden "
                          << golden.values[first_bad] << " (max error " << worst << " m, tolerance 1e-4 m)";
        }
    }
}

// `phasefusion sample` on either runtime (model/sample_motion.h promises the same motion to float
// tolerance): the same request gives the same period, the same number of denoiser calls and the same
// features to 1e-5 (measured 3e-8; the next seed moves them by 7e-4 or more), with and without a
// start pose, DDIM and DDPM, on the tiny model folder (sample_motion_torch reads folders only).
void expect_samples_agree(const std::filesystem::path& model, bool ddpm, const char* what) {
    SampleMotionRequest q;
    q.text     = "a person walks forward";
    q.n_frames = 90;
    q.steps    = 10;
    q.ddpm     = ddpm;
    q.seed     = 11;
    q.threads  = 1;
    for (const bool with_pose : {false, true}) {
        q.start_pose.clear();
        if (with_pose) {
            // The pose of frame 5 of a first sample: a raw feature frame the model could make.
            const auto first = sample_motion(model, q);
            q.start_pose.assign(first.features.row(5), first.features.row(5) + first.features.dim);
        }
        const auto a = sample_motion(model, q), b = sample_motion_torch(model, q);
        EXPECT_EQ(a.period_frames, b.period_frames) << what;
        EXPECT_EQ(a.n_calls, b.n_calls) << what;
        ASSERT_EQ(a.features.n_frames, 90) << what;
        ASSERT_EQ(b.features.n_frames, 90) << what;
        const double e = max_abs(a.features.values, b.features.values);
        std::cout << "[ sample ] " << what << (with_pose ? ", start pose" : "")
                  << ": max |torch-free - libtorch| = " << e << "\n";
        EXPECT_LT(e, 1e-5) << what << (with_pose ? ", start pose" : "");
        // Not trivially equal: another seed is another motion.
        auto other = q;
        other.seed = 12;
        EXPECT_GT(max_abs(a.features.values, sample_motion(model, other).features.values), 1e-4) << what;
    }
}

TEST(InferExactness, SampleMotionOnBothRuntimes) {
    test::TempDir dir;
    const auto tiny = make_tiny_model(dir.path());
    expect_samples_agree(tiny, false, "tiny model, DDIM");
    expect_samples_agree(tiny, true, "tiny model, DDPM (100 steps)");
}

TEST(InferExactness, BundledModel) {
    const auto p = default_model_path();
    ASSERT_TRUE(std::filesystem::exists(p)) << "the bundled model is missing: " << p;
    auto both = load_both(p);
    expect_stages_agree(both, "a person walks forward and waves", 50);
    expect_requests_agree(p, 10);
}

}  // namespace
}  // namespace phasefusion::model
