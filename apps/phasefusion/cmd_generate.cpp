// `phasefusion generate TEXT`: the main job. Text in, motion out, with the bundled default model.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "io/bvh_writer.h"
#include "io/joints_to_bvh.h"
#include "io/motion_json.h"
#include "io/motion_npy.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct GenerateFlags {
    std::string text, model, out, joints, sampler = "ddim";
    double seconds = 0;
    int frames     = 0;
    long long seed = 0;
    int samples = 1, steps = 50, threads = 0;
    double guidance = 2.5, eta = 0, period = 0;
    bool no_progress = false;
};

enum class OutKind { Bvh, Npy, Json };

OutKind out_kind(const std::string& out) {
    const std::string ext = fs::path(out).extension().string();
    if (ext == ".bvh") return OutKind::Bvh;
    if (ext == ".npy") return OutKind::Npy;
    if (ext == ".json") return OutKind::Json;
    PF_FAIL_INPUT((Where{out, 0, "-o"}), "unknown extension '{}'; use .bvh, .npy or .json", ext);
}

// walk.bvh, sample 2 of 3 -> walk.2.bvh (samples count from 1; one sample keeps the name).
fs::path sample_path(const fs::path& out, int i, int n) {
    if (n == 1) return out;
    fs::path p = out;
    return p.replace_filename(out.stem().string() + "." + std::to_string(i + 1) + out.extension().string());
}

}  // namespace

RunFn setup_generate(CLI::App& app) {
    auto f = std::make_shared<GenerateFlags>();
    app.add_option("text", f->text, "What the motion should be, e.g. \"a person walks forward\"")->required();
    auto* sec = app.add_option("--seconds", f->seconds, "Length in seconds at 20 fps (default 9.8: 196 frames)")
                    ->check(CLI::Range(0.05, 3600.0));
    app.add_option("--frames", f->frames, "Length in frames at 20 fps (instead of --seconds)")
        ->check(CLI::Range(1, 72000))
        ->excludes(sec);
    app.add_option("--seed", f->seed, "Random seed: the same request and seed give the same bytes")
        ->capture_default_str()
        ->check(CLI::Range(0LL, (1LL << 62)));
    app.add_option("--model", f->model, "Model file (default: the bundled models/phasefusion-default.pfb)");
    app.add_option("-o,--out", f->out, "Output: OUT.bvh (SMPL-22 skeleton), OUT.npy (263-d features) or OUT.json "
                                       "(joints per frame, the viewer's format)")
        ->required();
    app.add_option("--joints", f->joints, "Also write joint positions, float32 npy [T, 22, 3] (metres)");
    app.add_option("--samples", f->samples, "Variants to write (seeds K, K+1, ...: OUT.1.bvh, OUT.2.bvh, ...)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--steps", f->steps, "DDIM denoising steps")->capture_default_str()->check(CLI::Range(1, 1000));
    app.add_option("--sampler", f->sampler, "ddim or ddpm (all 1000 steps)")
        ->capture_default_str()
        ->check(CLI::IsMember({"ddim", "ddpm"}));
    app.add_option("--guidance", f->guidance, "Classifier-free guidance scale (1: off)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 20.0));
    app.add_option("--eta", f->eta, "DDIM eta (0: deterministic given the seed's start noise)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--period", f->period, "Frames per cycle, overriding the period the model predicts")
        ->check(CLI::Range(1.0, 100000.0));
    app.add_option("--threads", f->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_flag("--no-progress", f->no_progress, "No progress bar");
    return [f]() {
        const auto started = std::chrono::steady_clock::now();
        const OutKind kind = out_kind(f->out);
        if (!f->joints.empty())
            PF_EXPECT_INPUT(fs::path(f->joints).extension() == ".npy", (Where{f->joints, 0, "--joints"}),
                            "must end in .npy");
        const int frames = f->frames > 0 ? f->frames
                           : f->seconds > 0 ? std::max(1, static_cast<int>(std::lround(f->seconds * 20.0)))
                                            : 196;
        const fs::path model_path = f->model.empty() ? model::default_model_path() : fs::path(f->model);
        PF_EXPECT_INPUT(fs::exists(model_path), (Where{model_path.string(), 0, "--model"}),
                        "no model file here{}", f->model.empty() ? " (the bundled default model is missing from "
                                                                   "this checkout; pass --model FILE)"
                                                                 : "");
        auto gen = model::TextToMotion::load(model_path);
        if (auto unknown = gen.unknown_words(f->text); !unknown.empty()) {
            std::string words;
            for (const auto& w : unknown) words += (words.empty() ? "" : ", ") + w;
            log::warn("generate", "the model does not know: {} (read as <unk>; 'phasefusion info {}' lists its "
                                  "vocabulary)",
                      words, model_path.string());
        }
        const auto& info = gen.info();
        const auto& sk   = motion::t2m_skeleton();
        PF_EXPECT_INPUT(gen.feature_dim() == sk.feature_dim(), (Where{model_path.string(), 0, "pose_dim"}),
                        "{} features: generate writes the 22-joint HumanML3D skeleton only", gen.feature_dim());
        for (int i = 0; i < f->samples; ++i) {
            model::GenerateRequest q;
            q.text     = f->text;
            q.n_frames = frames;
            q.seed     = static_cast<uint64_t>(f->seed) + static_cast<uint64_t>(i);
            q.ddpm     = f->sampler == "ddpm";
            q.steps    = f->steps;
            q.eta      = f->eta;
            q.guidance = f->guidance;
            q.period   = f->period;
            q.threads  = f->threads;
            std::unique_ptr<ProgressBar> bar;
            q.on_step = [&](int done, int total) {
                if (!bar) bar = std::make_unique<ProgressBar>("generate", total, "step", f->no_progress);
                bar->advance(1);
                if (done == total) bar->finish();
            };
            model::GeneratedMotion m = gen.generate(q);
            const fs::path out       = sample_path(f->out, i, f->samples);
            json request = {{"text", f->text},         {"frames", frames},       {"seconds", frames / 20.0},
                            {"fps", 20.0},             {"seed", q.seed},         {"sampler", f->sampler},
                            {"steps", m.n_denoiser_calls}, {"guidance", f->guidance}, {"eta", f->eta},
                            {"period_override", f->period}};
            json timing = {{"predicted", {{"period", m.predicted.period},
                                          {"lead_in", m.predicted.lead_in},
                                          {"lead_out", m.predicted.lead_out}}},
                           {"used", {{"ts", m.grid.ts}, {"te", m.grid.te}, {"cycles", m.grid.n_cycles},
                                     {"period", m.grid.period}}}};
            json provenance = {{"request", request},
                               {"model", {{"name", info.name}, {"sha256", info.digest}, {"licence", info.licence},
                                          {"file", fs::absolute(model_path).lexically_normal().string()}}},
                               {"program", {{"name", "phasefusion"}, {"version", kPhasefusionVersion}}},
                               {"timing", timing}};
            json segments = json::array({{{"text", f->text}, {"start_frame", 0}, {"end_frame", frames},
                                          {"timing", timing}}});
            // Everything is formatted before anything is written; each file is atomic.
            if (!f->joints.empty())
                io::write_joints_npy(sample_path(f->joints, i, f->samples), m.joints);
            switch (kind) {
                case OutKind::Bvh: {
                    io::JointsToBVHOptions bo;
                    bo.fps = 20.0;
                    io::write_bvh(out, io::joints_to_bvh(m.joints, sk, bo));
                    break;
                }
                case OutKind::Npy: io::write_features_npy(out, m.features); break;
                case OutKind::Json:
                    io::write_motion_json(out, m.joints, sk, 20.0, segments.dump(), provenance.dump());
                    break;
            }
            if (kind != OutKind::Json) {
                json side          = provenance;
                side["segments"]   = segments;
                side["output"]     = out.filename().string();
                write_file_atomic(out.string() + ".json", side.dump(1) + "\n");
            }
            const double wall =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            log::info("generate", "{}: {} frames ({:.1f} s at 20 fps) of \"{}\", seed {}, period {:.1f} frames, "
                                  "{:.2f} s so far",
                      out.string(), frames, frames / 20.0, f->text, q.seed, m.grid.period, wall);
            std::fprintf(stdout, "%s\n", out.string().c_str());
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
