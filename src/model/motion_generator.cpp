#include "model/motion_generator.h"

#include <torch/torch.h>

#include "core/error.h"
#include "phase/pae_model_file.h"

namespace phasefusion::model {
using diffusion::kDiffusionModelFile;
using diffusion::load_diffusion_model;
using diffusion::SamplerKind;
namespace fs = std::filesystem;

MotionGenerator MotionGenerator::load(const fs::path& model_dir, const ClipSource& clip) {
    const fs::path pae = fs::is_directory(model_dir) ? model_dir / phase::kPAEModelFile : model_dir;
    PF_EXPECT_INPUT(fs::exists(pae), (Where{pae.string(), 0, ""}), "no pae.pfb in the model folder");
    DiffusionModel m        = load_diffusion_model(model_dir, clip);
    phase::PhaseCodec codec = phase::PhaseCodec::load(pae);
    PF_EXPECT_INPUT(codec.n_phases() == m.n_phases && codec.feature_dim() == m.pose_dim,
                    (Where{pae.string(), 0, "config.n_phases"}),
                    "the PAE has {} phases and {} features, the diffusion model was trained on {} and {}",
                    codec.n_phases(), codec.feature_dim(), m.n_phases, m.pose_dim);
    return {std::move(m), std::move(codec)};
}

MotionGenerator::MotionGenerator(DiffusionModel model, phase::PhaseCodec codec)
    : model_(std::move(model)), codec_(std::move(codec)) {}

torch::Tensor MotionGenerator::sample_phase_params(const MotionRequest& r) const {
    PF_EXPECT_INPUT(!r.captions.empty(), (Where{"", 0, "--text"}), "no caption to generate from");
    torch::Tensor poses;
    if (!r.start_poses.empty()) {
        PF_EXPECT_INPUT(r.start_poses.size() == r.captions.size(), (Where{"", 0, "--start-pose"}),
                        "one start pose per caption");
        const int D = model_.pose_dim;
        std::vector<float> flat;
        for (const auto& p : r.start_poses) {
            PF_EXPECT_INPUT(static_cast<int>(p.size()) == D, (Where{"", 0, "--start-pose"}),
                            "a start pose has {} values, the model expects {}", p.size(), D);
            flat.insert(flat.end(), p.begin(), p.end());
        }
        poses = model_.normalize_pose(
            torch::from_blob(flat.data(), {static_cast<int64_t>(r.start_poses.size()), D}, torch::kFloat)
                .clone());
    }
    return model_.sample_phase_params(r.captions, poses, r.sampler);
}

double default_period_frames(const DiffusionModel& model) {
    return model.period_frames > 0 ? model.period_frames : 40.0;
}

std::vector<motion::FeatureFrames> MotionGenerator::decode(const torch::Tensor& X, int n_frames,
                                                           double period) const {
    PF_EXPECT_INPUT(n_frames >= 1 && n_frames <= 100000, (Where{"", 0, "--frames"}),
                    "frames must be in [1, 100000], got {}", n_frames);
    if (period <= 0) period = default_period_frames(model_);
    PF_EXPECT_INPUT(period >= 1 && period <= 100000, (Where{"", 0, "--period"}),
                    "period must be in [1, 100000] frames, got {}", period);
    auto [k, periodic] = phase::PhaseCodec::looped_time(n_frames, period);  // [1, T]
    return decode_grid(X, k, periodic);
}

std::vector<motion::FeatureFrames> MotionGenerator::decode_grid(const torch::Tensor& X,
                                                                const torch::Tensor& k,
                                                                const torch::Tensor& periodic) const {
    PF_CHECK(k.dim() == 2 && k.size(0) == 1 && periodic.sizes() == k.sizes(),
             "k and periodic must be [1, T]");
    torch::NoGradGuard no_grad;
    const int64_t B    = X.size(0);
    const int n_frames = static_cast<int>(k.size(1));
    auto norm = codec_.decode(X, k.expand({B, n_frames}), periodic.expand({B, n_frames}));  // [B, T, D]
    auto mean = torch::tensor(codec_.mean()), std = torch::tensor(codec_.std());
    auto raw = (norm * std + mean).contiguous();
    std::vector<motion::FeatureFrames> out;
    const int D = codec_.feature_dim();
    for (int64_t b = 0; b < B; ++b) {
        motion::FeatureFrames f(n_frames, D);
        auto row = raw[b].contiguous();
        std::copy(row.data_ptr<float>(), row.data_ptr<float>() + row.numel(), f.values.begin());
        out.push_back(std::move(f));
    }
    return out;
}

std::vector<motion::FeatureFrames> MotionGenerator::generate(const MotionRequest& r) const {
    return decode(sample_phase_params(r), r.n_frames, r.period_frames);
}

}  // namespace phasefusion::model

// sample_motion.h
#include "core/runtime.h"
#include "model/sample_motion.h"

namespace phasefusion::model {

SampleMotionResult sample_motion_torch(const std::filesystem::path& model_dir, const SampleMotionRequest& q) {
    torch::set_num_threads(q.threads > 0 ? q.threads : runtime_threads());
    auto gen = MotionGenerator::load(model_dir, {q.clip_archive, q.clip_vocab});
    MotionRequest r;
    r.captions      = {q.text};
    r.n_frames      = q.n_frames;
    r.period_frames = q.period_frames;
    if (!q.start_pose.empty()) r.start_poses = {q.start_pose};
    r.sampler.kind           = q.ddpm ? SamplerKind::DDPM : SamplerKind::DDIM;
    r.sampler.steps          = q.steps;
    r.sampler.eta            = q.eta;
    r.sampler.seed           = q.seed;
    r.sampler.guidance.scale = q.guidance;
    const int N              = gen.model().config.diffusion_steps;
    PF_EXPECT_INPUT(q.ddpm || q.steps <= N, (Where{"", 0, "--steps"}), "at most {} DDIM steps for this model",
                    N);
    SampleMotionResult out;
    out.n_calls = q.ddpm ? N : q.steps;
    int done    = 0;
    if (q.on_step) r.sampler.on_step = [&] { q.on_step(++done, out.n_calls); };
    out.features = gen.generate(r).front();
    // The period decode() used, not the model's field (0 on models that predate it).
    out.period_frames = q.period_frames > 0 ? q.period_frames : default_period_frames(gen.model());
    return out;
}

}  // namespace phasefusion::model
