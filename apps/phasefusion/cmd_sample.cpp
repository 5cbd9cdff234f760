#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_driver.h"
#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "model/sample_motion.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"
#ifndef PF_HAVE_TORCH
#include "companion_executable.h"
#endif

namespace phasefusion::cli {

namespace {

struct SampleFlags {
    std::string model, text, start_pose, sampler = "ddim", out, joints, clip, vocab;
    int steps = 50, frames = 120, threads = 0;
    double guidance = 2.5, period = 0, eta = 0;
    long long seed   = 0;
    bool no_progress = false;
};

// A .npy of one feature frame [D] or a clip [T, D] (its last frame: the pose to continue from).
std::vector<float> read_start_pose(const std::string& path, int dim) {
    io::NpyArray a = io::read_npy(path);
    PF_EXPECT_INPUT((a.shape.size() == 1 && a.shape[0] == static_cast<size_t>(dim)) ||
                        (a.shape.size() == 2 && a.shape[0] >= 1 && a.shape[1] == static_cast<size_t>(dim)),
                    (Where{path, 0, "shape"}), "expected [{}] or [T, {}], got {}", dim, dim,
                    io::shape_to_string(a.shape));
    std::vector<float> pose(a.values.end() - dim, a.values.end());
    for (float v : pose) PF_EXPECT_INPUT(std::isfinite(v), (Where{path, 0, "values"}), "non-finite value");
    return pose;
}

}  // namespace

RunFn setup_sample(CLI::App& app) {
    auto f = std::make_shared<SampleFlags>();
    app.add_option("--model", f->model, "Model folder with pae.pfb and diffusion.pfb")->required();
    app.add_option("--text", f->text, "The caption to generate from")->required();
    app.add_option("--start-pose", f->start_pose,
                   "npy of one 263-d feature frame, or [T, 263] (its last frame); default: no pose");
    app.add_option("--steps", f->steps, "DDIM denoising steps (DDPM always runs all of the schedule's)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--guidance", f->guidance, "Classifier-free guidance scale s (1: conditional only)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 100.0));
    app.add_option("--sampler", f->sampler, "ddim or ddpm")
        ->capture_default_str()
        ->check(CLI::IsMember({"ddim", "ddpm"}));
    app.add_option("--eta", f->eta, "DDIM eta (0: deterministic)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--frames", f->frames, "Frames to generate")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--period", f->period,
                   "Frames per period of the signal (default: the training segments' mean te - ts)")
        ->check(CLI::Range(1.0, 100000.0));
    app.add_option("--seed", f->seed, "Random seed (same seed, same output)")
        ->capture_default_str()
        ->check(CLI::Range(0LL, (1LL << 62)));
    app.add_option("--threads", f->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_option("--out", f->out,
                   "Raw 263-d features, float32 npy [N, 263]; a sidecar OUT.json records the request")
        ->required();
    app.add_option("--joints", f->joints, "Also write recovered joint positions, float32 npy [N, 22, 3]");
    app.add_option("--clip", f->clip, "CLIP models: the archive, if not where the model recorded it");
    app.add_option("--vocab", f->vocab,
                   "CLIP models: the BPE vocabulary, if not where the model recorded it");
    app.add_flag("--no-progress", f->no_progress, "No progress bar");
    return [f]() {
        model::SampleMotionRequest q;
        q.text          = f->text;
        q.n_frames      = f->frames;
        q.period_frames = f->period;
        if (!f->start_pose.empty())
            q.start_pose = read_start_pose(f->start_pose, model::model_pose_dim(f->model));
        q.ddpm         = f->sampler == "ddpm";
        q.steps        = f->steps;
        q.eta          = f->eta;
        q.guidance     = f->guidance;
        q.seed         = static_cast<uint64_t>(f->seed);
        q.threads      = f->threads;
        q.clip_archive = f->clip;
        q.clip_vocab   = f->vocab;
        std::unique_ptr<ProgressBar> bar;
        q.on_step = [&](int done, int total) {
            if (!bar) bar = std::make_unique<ProgressBar>("sample", total, "step", f->no_progress);
            bar->advance(1);
            if (done == total) bar->finish();
        };
#ifdef PF_HAVE_TORCH
        auto result = model::sample_motion_torch(f->model, q);
#else
        // The torch-free runtime reads the built-in text encoder; CLIP's text tower runs on libtorch.
        if (model::model_text_encoder(f->model) == "clip") run_in(Executable::Torch, invocation_args());
        auto result = model::sample_motion(f->model, q);
#endif
        const int n_calls   = result.n_calls;
        const auto& feats   = result.features;
        double period       = result.period_frames;
        nlohmann::json side = {
            {"text", f->text},     {"seed", f->seed},         {"sampler", f->sampler},
            {"steps", n_calls},    {"eta", f->eta},           {"guidance", f->guidance},
            {"frames", f->frames}, {"period_frames", period}, {"start_pose", f->start_pose},
            {"model", f->model}};
        if (!f->joints.empty()) {
            motion::HmlLayout layout((feats.dim - 8) / 12 + 1);
            PF_EXPECT_INPUT(layout.dim == feats.dim, (Where{f->model, 0, "pose_dim"}),
                            "{} features is not a HumanML3D layout; cannot recover joints", feats.dim);
            io::write_joints_npy(f->joints, motion::recover_from_ric(feats, layout.n_joints));
        }
        io::write_features_npy(f->out, feats);
        write_file_atomic(f->out + ".json", side.dump(1) + "\n");
        log::info("sample", "{}: {} frames from \"{}\" (seed {}, {} {} steps, guidance {})", f->out,
                  feats.n_frames, f->text, f->seed, f->sampler, n_calls, f->guidance);
        return 0;
    };
}

}  // namespace phasefusion::cli
