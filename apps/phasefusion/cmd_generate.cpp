// `phasefusion generate TEXT`: the main job. Text in, motion out, with the bundled default model.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "compose/root_motion.h"
#include "compose/timeline.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/parse.h"
#include "core/progress.h"
#include "data/motion_source.h"
#include "io/motion_npy.h"
#include "model/generate_settings.h"
#include "model/generation_output.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct GenerateFlags {
    std::string text, model, out, joints, sampler = "ddim", timeline, start_pose, rig = "auto";
    std::string path, arrive;
    std::vector<std::string> keyframes;
    std::vector<double> seconds;
    std::vector<int> frames;
    std::vector<std::string> then, mix;
    std::vector<double> mix_weight;
    long long seed = static_cast<long long>(model::kDefaultSeed);
    int samples = 1, steps = model::kDefaultSteps, threads = 0, blend_frames = -1, start_frame = -1;
    double guidance = model::kDefaultGuidance, eta = 0, period = 0;
    double fps = model::kDefaultFps, tempo = model::kDefaultTempo;
    bool loop = false, in_place = false, no_join_pose = false, no_progress = false, at_origin = false;
    bool no_cleanup = false, raw = false;
    double pose_guidance = model::kDefaultPoseGuidance;
};

// --arrive x,z[,heading]
compose::ArriveSpec parse_arrive(const std::string& text) {
    std::vector<double> v;
    size_t from = 0;
    while (from <= text.size()) {
        const size_t comma = std::min(text.find(',', from), text.size());
        v.push_back(parse_double(std::string_view(text).substr(from, comma - from), Where{"", 0, "--arrive"},
                                 -compose::kTimelineMaxCoordinate, compose::kTimelineMaxCoordinate));
        from = comma + 1;
    }
    PF_EXPECT_INPUT(v.size() == 2 || v.size() == 3, (Where{"", 0, "--arrive"}),
                    "must be x,z or x,z,heading (metres, degrees), got \"{}\"", text);
    compose::ArriveSpec a;
    a.x = v[0];
    a.z = v[1];
    if (v.size() == 3) a.heading = v[2];
    return a;
}

// --keyframe FRAME:FILE[:SOURCE_FRAME]
compose::KeyframeSpec read_keyframe(const std::string& text, const std::string& rig) {
    const Where where{"", 0, "--keyframe"};
    const size_t colon = text.find(':');
    PF_EXPECT_INPUT(colon != std::string::npos && colon > 0, where,
                    "must be FRAME:FILE[:SOURCE_FRAME], e.g. 40:pose.npy, got \"{}\"", text);
    compose::KeyframeSpec key;
    key.frame = static_cast<int>(parse_int(std::string_view(text).substr(0, colon), where, 0, 100000000));
    std::string file  = text.substr(colon + 1);
    int source_frame  = 0;
    const size_t last = file.rfind(':');
    if (last != std::string::npos && last + 1 < file.size() &&
        file.find_first_not_of("0123456789", last + 1) == std::string::npos) {
        source_frame =
            static_cast<int>(parse_int(std::string_view(file).substr(last + 1), where, 0, 100000000));
        file = file.substr(0, last);
    }
    const data::SourceMotion source = data::read_motion_features(file, motion::t2m_skeleton(), rig, 20.0);
    PF_EXPECT_INPUT(source_frame >= 0 && source_frame < source.joints.n_frames,
                    (Where{file, 0, "--keyframe"}), "frame {} is outside the file's frames [0, {}]",
                    source_frame, source.joints.n_frames - 1);
    const motion::JointPositions pose = motion::joint_frames(source.joints, source_frame, source_frame + 1);
    key.joints                        = pose.xyz;
    return key;
}

// The segments the command line gives: TEXT, then one per --then, each taking the --seconds,
// --frames, --mix and --mix-weight that follow it (before the first --then: TEXT's). CLI11 keeps
// every occurrence of an option in order, and parse_order() says how they interleave.
std::vector<compose::TimelineSegment> segments_from_args(const CLI::App& app, const GenerateFlags& f) {
    std::vector<compose::TimelineSegment> segs(1);
    segs[0].text  = f.text;
    size_t i_then = 0, i_sec = 0, i_frames = 0, i_mix = 0, i_weight = 0;
    for (const CLI::Option* o : app.parse_order()) {
        const std::string name = o->get_name();
        auto& cur              = segs.back();
        if (name == "--then") {
            compose::TimelineSegment s;
            s.text = f.then.at(i_then++);
            segs.push_back(s);
        } else if (name == "--seconds") {
            PF_EXPECT_INPUT(cur.seconds == 0 && cur.frames == 0, (Where{"", 0, "--seconds"}),
                            "segment {} (\"{}\") has two lengths; give one --seconds or --frames per segment",
                            segs.size(), cur.text);
            cur.seconds = f.seconds.at(i_sec++);
        } else if (name == "--frames") {
            PF_EXPECT_INPUT(cur.seconds == 0 && cur.frames == 0, (Where{"", 0, "--frames"}),
                            "segment {} (\"{}\") has two lengths; give one --seconds or --frames per segment",
                            segs.size(), cur.text);
            cur.frames = f.frames.at(i_frames++);
        } else if (name == "--mix") {
            PF_EXPECT_INPUT(!cur.mix, (Where{"", 0, "--mix"}), "segment {} (\"{}\") has two --mix",
                            segs.size(), cur.text);
            cur.mix = compose::MixSpec{f.mix.at(i_mix++), 0.5};
        } else if (name == "--mix-weight") {
            PF_EXPECT_INPUT(cur.mix, (Where{"", 0, "--mix-weight"}),
                            "give --mix TEXT before its --mix-weight");
            cur.mix->weight = f.mix_weight.at(i_weight++);
        }
    }
    return segs;
}

model::MotionFormat out_kind(const std::string& out) {
    const std::string ext = fs::path(out).extension().string();
    if (ext == ".bvh") return model::MotionFormat::Bvh;
    if (ext == ".npy") return model::MotionFormat::Npy;
    if (ext == ".json") return model::MotionFormat::Json;
    if (ext == ".glb") return model::MotionFormat::Glb;
    PF_FAIL_INPUT((Where{out, 0, "-o"}), "unknown extension '{}'; use .bvh, .npy, .json or .glb", ext);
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
    app.add_option("text", f->text, "What the motion should be, e.g. \"a person walks forward\"");
    app.add_option("--seconds", f->seconds,
                   "Length of the segment before it in seconds (default 9.8); repeatable, one per segment")
        ->check(CLI::Range(0.05, 3600.0))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--frames", f->frames, "Length of the segment in frames at --fps (instead of --seconds)")
        ->check(CLI::Range(1, 864000))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--then", f->then,
                   "Another prompt after the one before, starting from the pose it ends in; repeatable, each "
                   "followed by its own --seconds or --frames")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--timeline", f->timeline,
                   "A JSON file of segments (texts with seconds or frames, seeds, guidance, blends; see "
                   "docs/formats.md) instead of TEXT and --then");
    app.add_option("--mix", f->mix, "Blend the segment's prompt with this one (paper fig. 3)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--mix-weight", f->mix_weight, "Weight of the --mix prompt, 0..1 (default 0.5)")
        ->check(CLI::Range(0.0, 1.0))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option(
           "--blend-frames", f->blend_frames,
           "Frames (at --fps) over which each join cross-fades the two phase signals (0: a cut; default: "
           "30 frames at 20 fps, shrunk to fit the segments)")
        ->check(CLI::Range(0, 2000));
    app.add_option("--fps", f->fps, "Output frame rate, 1..240: read off the phase signal between frames")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 240.0));
    app.add_option("--tempo", f->tempo,
                   "Play faster (2) or slower (0.5): the time control and root speed scale")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 2.0));
    app.add_flag("--loop", f->loop, "A loop: whole cycles, the last frame flowing into the first");
    app.add_flag("--in-place", f->in_place, "With --loop: no root travel or turning (for game engines)");
    app.add_option(
        "--start-pose", f->start_pose,
        "Continue from existing motion: a .bvh (through the import rigs) or a .npy of features [T, 263] "
        "or joints [T, 22, 3] at 20 fps");
    app.add_option("--start-frame", f->start_frame,
                   "The frame of --start-pose to start from (default: the last)")
        ->check(CLI::Range(0, 100000000));
    app.add_flag("--at-origin", f->at_origin,
                 "Keep the output at the origin facing +Z instead of where the --start-pose frame stands");
    app.add_option("--rig", f->rig, "Rig map for a --start-pose BVH: auto, a built-in name or a map file")
        ->capture_default_str();
    app.add_option("--path", f->path,
                   "Follow a path on the floor: FILE.json {\"points\": [[x, z], ...], \"times\": [s, ...]} "
                   "(metres; times optional, one per point). The take starts at the first point facing the "
                   "second and ends at the last; without times its length comes from the path "
                   "(docs/control.md)");
    app.add_option("--arrive", f->arrive,
                   "End at a spot: x,z[,heading] (metres; heading in degrees, 0 faces +Z, 90 faces +X)");
    app.add_option("--keyframe", f->keyframes,
                   "Meet a pose at an output frame: FRAME:FILE[:SOURCE_FRAME], FILE a .npy of joints "
                   "[T, 22, 3] or features [T, 263] or a .bvh (SOURCE_FRAME default 0); its root position "
                   "and heading come from the take. Repeatable")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_flag("--no-join-pose", f->no_join_pose,
                 "Ablation: sample each --then segment without the pose the one before ends in");
    app.add_option("--pose-guidance", f->pose_guidance,
                   "Guidance weight of the pose each --then segment starts from (the paper's: the same as "
                   "--guidance, which --start-pose always uses)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 20.0));
    app.add_option("--seed", f->seed,
                   "Random seed (segment i uses seed + i): the same request and seed give the same bytes")
        ->capture_default_str()
        ->check(CLI::Range(0LL, (1LL << 62)));
    app.add_option("--model", f->model, "Model file (default: the bundled models/phasefusion-default.pfb)");
    app.add_option("-o,--out", f->out,
                   "Output: OUT.bvh (SMPL-22 skeleton), OUT.npy (263-d features), OUT.json "
                   "(joints per frame, the viewer's format) or OUT.glb (glTF 2.0: skin and animation)")
        ->required();
    app.add_option("--joints", f->joints, "Also write joint positions, float32 npy [T, 22, 3] (metres)");
    app.add_option("--samples", f->samples,
                   "Variants to write (seeds K, K+1, ...: OUT.1.bvh, OUT.2.bvh, ...)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--steps", f->steps, "DDIM denoising steps")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--sampler", f->sampler, "ddim or ddpm (all 1000 steps)")
        ->capture_default_str()
        ->check(CLI::IsMember({"ddim", "ddpm"}));
    app.add_option("--guidance", f->guidance, "Classifier-free guidance scale (1: off)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 20.0));
    app.add_option("--eta", f->eta, "DDIM eta (0: deterministic given the seed's start noise)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--period", f->period,
                   "Frames (at 20 fps) per cycle, overriding the period the model predicts")
        ->check(CLI::Range(1.0, 100000.0));
    app.add_flag("--no-cleanup", f->no_cleanup,
                 "No clean-up: the joints as the features recover them, feet sliding and bones "
                 "stretching (the bytes of builds before the clean-up; docs/cleanup.md)");
    app.add_flag("--raw", f->raw,
                 "Joint outputs (.json, --joints, the BVH's fit) as the features recover them, for "
                 "comparison; the .json keeps the clean-up's contacts");
    app.add_option("--threads", f->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_flag("--no-progress", f->no_progress, "No progress bar");
    return [f, &app]() {
        const auto started             = std::chrono::steady_clock::now();
        const model::MotionFormat kind = out_kind(f->out);
        if (!f->joints.empty())
            PF_EXPECT_INPUT(fs::path(f->joints).extension() == ".npy", (Where{f->joints, 0, "--joints"}),
                            "must end in .npy");
        compose::Timeline tl;
        if (!f->timeline.empty()) {
            for (const char* o : {"text", "--then", "--seconds", "--frames", "--mix", "--mix-weight"})
                PF_EXPECT_INPUT(app.count(o) == 0, (Where{f->timeline, 0, o}),
                                "the timeline file gives the segments; drop {} or --timeline",
                                std::string(o) == "text" ? "TEXT" : o);
            tl = compose::read_timeline_file(f->timeline);
        } else {
            PF_EXPECT_INPUT(
                !f->text.empty(), (Where{"", 0, "TEXT"}),
                "say what the motion should be, e.g. phasefusion generate \"a person walks forward\" "
                "-o walk.bvh (or give --timeline FILE)");
            tl.segments = segments_from_args(app, *f);
        }
        if (!f->path.empty()) tl.path = compose::read_path_file(f->path);
        if (!f->arrive.empty()) tl.arrive = parse_arrive(f->arrive);
        for (size_t i = 0; i < f->keyframes.size(); ++i)
            tl.keyframes.push_back(read_keyframe(f->keyframes[i], f->rig));
        compose::validate_control(tl, f->timeline);
        PF_EXPECT_INPUT(!(tl.path || tl.arrive) || f->start_pose.empty() || f->at_origin,
                        (Where{"", 0, "--start-pose"}),
                        "a path places the take; continuing from --start-pose would move it off the path "
                        "(add --at-origin to keep the take on the path)");
        if ((tl.path || tl.arrive || !tl.keyframes.empty()) && kind == model::MotionFormat::Npy)
            log::warn("generate",
                      "{} holds the model's features, which a path or keyframe does not change; the "
                      "controlled motion is in .json, .bvh, .glb and --joints",
                      f->out);
        // Flags given on the command line win over the file's top level.
        auto pick = [&](const char* flag, auto cli, const auto& file) {
            return app.count(flag) > 0 || !file ? cli : *file;
        };
        const double fps   = pick("--fps", f->fps, tl.fps);
        const double tempo = pick("--tempo", f->tempo, tl.tempo);
        const auto seed0   = static_cast<uint64_t>(pick("--seed", static_cast<uint64_t>(f->seed), tl.seed));
        const double guid  = pick("--guidance", f->guidance, tl.guidance);
        const int blend    = pick("--blend-frames", f->blend_frames, tl.blend_frames);
        const bool loop = f->loop || tl.loop, in_place = f->in_place || tl.in_place;
        PF_EXPECT_INPUT(!in_place || loop, (Where{"", 0, "--in-place"}), "only with --loop");

        const fs::path model_path = f->model.empty() ? model::default_model_path() : fs::path(f->model);
        PF_EXPECT_INPUT(fs::exists(model_path), (Where{model_path.string(), 0, "--model"}),
                        "no model file here{}",
                        f->model.empty() ? " (the bundled default model is missing from "
                                           "this checkout; pass --model FILE)"
                                         : "");
        const auto& sk = motion::t2m_skeleton();
        std::vector<float> start_pose;
        data::SourceMotion source;
        int source_frame = -1;
        if (!f->start_pose.empty()) {
            source       = data::read_motion_features(f->start_pose, sk, f->rig, 20.0);
            start_pose   = data::pick_frame(source.features, f->start_frame, f->start_pose);
            source_frame = f->start_frame < 0 ? source.features.n_frames - 1 : f->start_frame;
        } else {
            PF_EXPECT_INPUT(app.count("--start-frame") == 0 && !f->at_origin, (Where{"", 0, "--start-frame"}),
                            "--start-frame and --at-origin only with --start-pose");
        }
        auto gen         = model::TextToMotion::load(model_path);
        const auto& info = gen.info();
        PF_EXPECT_INPUT(gen.feature_dim() == sk.feature_dim(), (Where{model_path.string(), 0, "pose_dim"}),
                        "{} features: generate writes the 22-joint HumanML3D skeleton only",
                        gen.feature_dim());
        model::GenerateSettings gs;
        gs.fps           = fps;
        gs.tempo         = tempo;
        gs.seed          = seed0;
        gs.guidance      = guid;
        gs.blend_frames  = blend;
        gs.loop          = loop;
        gs.in_place      = in_place;
        gs.join_pose     = !f->no_join_pose;
        gs.pose_guidance = f->pose_guidance;
        gs.ddpm          = f->sampler == "ddpm";
        gs.steps         = f->steps;
        gs.eta           = f->eta;
        gs.period        = f->period;
        gs.threads       = f->threads;
        gs.cleanup       = !f->no_cleanup && tl.cleanup;
        PF_EXPECT_INPUT(!f->raw || gs.cleanup, (Where{"", 0, "--raw"}),
                        "--raw shows the raw joints beside the clean-up's contacts; drop --no-cleanup "
                        "(which alone gives the raw joints)");
        model::ProvenanceSources sources;
        sources.start_pose      = f->start_pose;
        sources.start_frame     = f->start_frame;
        sources.timeline        = f->timeline;
        sources.model_file      = model_path;
        sources.program_version = kPhasefusionVersion;
        for (const std::string& notice :
             model::request_notices(gen, model::request_from_timeline(tl, gs), model_path.string()))
            log::warn("generate", "{}", notice);
        for (int i = 0; i < f->samples; ++i) {
            model::GenerateRequest q = model::request_from_timeline(tl, gs, i);
            q.start_pose             = start_pose;
            std::unique_ptr<ProgressBar> bar;
            q.on_step = [&](int done, int total) {
                if (!bar) bar = std::make_unique<ProgressBar>("generate", total, "step", f->no_progress);
                bar->advance(1);
                if (done == total) bar->finish();
            };
            model::GeneratedMotion m = gen.generate(q);
            if (f->raw) m.joints = m.raw_joints;
            // Frame 0 stands where the given frame stands, facing where it faces.
            if (source_frame >= 0 && !f->at_origin)
                compose::continue_from(m.joints, source.joints, source_frame);
            const fs::path out    = sample_path(f->out, i, f->samples);
            const int frames      = m.joints.n_frames;
            const auto& first     = q.segments.front();
            const json segs       = model::generated_segments_json(m, q);
            const json provenance = model::generated_provenance_json(m, q, info, sources);
            // Everything is formatted before anything is written; each file is atomic.
            const std::string bytes = model::format_generated_motion(kind, m, segs, provenance);
            if (!f->joints.empty()) io::write_joints_npy(sample_path(f->joints, i, f->samples), m.joints);
            write_file_atomic(out, bytes);
            if (kind != model::MotionFormat::Json)
                write_file_atomic(out.string() + ".json",
                                  model::format_side_json(segs, provenance, out.filename().string()));
            const double wall =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            std::string what = "\"" + first.text + "\"";
            if (m.segments.size() > 1) what += fmt::format(" and {} more segment(s)", m.segments.size() - 1);
            if (loop) what += fmt::format(", a loop of {} cycle(s)", m.loop_cycles);
            log::info("generate", "{}: {} frames ({:.2f} s at {:g} fps) of {}, seed {}, {:.2f} s so far",
                      out.string(), frames, frames / fps, fps, what, first.seed, wall);
            std::fprintf(stdout, "%s\n", out.string().c_str());
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
