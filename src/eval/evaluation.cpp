#include "eval/evaluation.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>

#include "core/error.h"
#include "core/progress.h"
#include "data/dataset_dir.h"
#include "eval/guo_evaluator.h"
#include "eval/text_motion_metrics.h"
#include "eval/transition_evaluation.h"
#include "model/text_to_motion.h"
#include "motion/hml_features.h"
#include "motion/hml_skeleton.h"
#include "phase/pae_model_file.h"
#include "phase/phase_codec.h"

namespace phasefusion::eval {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

std::vector<float> rows_of(const torch::Tensor& t) {
    auto c = t.to(torch::kFloat).contiguous();
    return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// np.random.choice(n, k, replace=False) in spirit: k distinct indices, from our own generator.
std::vector<int64_t> choose(std::mt19937_64& rng, int64_t n, int64_t k) {
    std::vector<int64_t> all(static_cast<size_t>(n));
    std::iota(all.begin(), all.end(), 0);
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(static_cast<size_t>(k));
    return all;
}

struct Metrics {
    std::vector<double> top1, top2, top3, mm_dist, fid, diversity, multimodality;
};

json mean_ci(const std::vector<double>& v) {
    if (v.empty()) return nullptr;
    const double n = static_cast<double>(v.size());
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / n;
    double s2      = 0;
    for (double x : v) s2 += (x - m) * (x - m);
    const double sd = v.size() > 1 ? std::sqrt(s2 / (n - 1)) : 0.0;
    return {{"mean", m}, {"ci95", 1.96 * sd / std::sqrt(n)}, {"values", v}};
}

std::string cell(const json& j, int digits) {
    if (j.is_null()) return "-";
    return fmt::format("{:.{}f} ± {:.{}f}", j["mean"].get<double>(), digits, j["ci95"].get<double>(), digits);
}

// A 1x take of `text` for the clip `id` (n frames), constrained by the clip as `control` says, scored
// on features extracted from its joints: a path or key pose changes the joints, not the model's
// features. One frame more than n is generated so that the features have n rows.
motion::FeatureFrames controlled_features(const model::TextToMotion& gen, const data::DatasetDir& dir,
                                          const std::string& id, const std::string& text, int n,
                                          uint64_t seed, double guidance, model::GenerateRequest q,
                                          const std::string& control) {
    const auto& sk                    = motion::t2m_skeleton();
    q.segments                        = {model::PromptSegment::of(text, n + 1, seed, guidance)};
    const motion::JointPositions real = dir.read_joints(id);
    const int T                       = std::min(real.n_frames, n + 1);
    if (control == "path") {
        // The real root every half second (and at the end), without points closer than 5 cm: a
        // standing clip keeps no path.
        compose::PathSpec path;
        std::vector<int> frames;
        for (int t = 0; t < T - 1; t += 10) frames.push_back(t);
        frames.push_back(T - 1);
        for (int t : frames) {
            const motion::Vec3 r = real.at(t, 0);
            if (!path.points.empty() &&
                std::hypot(r.x - path.points.back()[0], r.z - path.points.back()[1]) < 0.05) {
                if (t != T - 1 || path.points.size() < 2) continue;
                path.points.pop_back();  // the end keeps its time; the point before it goes
                path.times.pop_back();
            }
            path.points.push_back({r.x, r.z});
            path.times.push_back(t / 20.0);
        }
        if (path.points.size() >= 2 && T == n + 1) q.path = path;
    } else if (control == "keyframe") {
        compose::KeyframeSpec key;
        key.frame                         = std::min(n / 2, real.n_frames - 1);
        const motion::JointPositions pose = motion::joint_frames(real, key.frame, key.frame + 1);
        key.joints                        = pose.xyz;
        q.keyframes                       = {key};
    }
    const model::GeneratedMotion m = gen.generate(q);
    motion::FeatureFrames f        = motion::extract_hml_features(m.joints, sk).features;  // [n, D]
    f.n_frames                     = std::min(f.n_frames, n);
    f.values.resize(static_cast<size_t>(f.n_frames) * f.dim);
    return f;
}

}  // namespace

EvaluationReport evaluate(const EvaluationOptions& o) {
    PF_EXPECT_INPUT(o.replications >= 1, (Where{"", 0, "--replications"}), "must be >= 1");
    for (int L : o.lengths)
        PF_EXPECT_INPUT(L >= 1 && L <= 10, (Where{"", 0, "--lengths"}), "lengths are multiples 1..10, got {}",
                        L);
    for (const auto& m : o.modes)
        PF_EXPECT_INPUT(m == "repetition" || m == "generative", (Where{"", 0, "--modes"}),
                        "modes are repetition and generative, got '{}'", m);
    PF_EXPECT_INPUT(
        o.control.empty() || o.control == "joints" || o.control == "path" || o.control == "keyframe",
        (Where{"", 0, "--control"}), "is joints, path or keyframe, got '{}'", o.control);
    auto gen = model::TextToMotion::load(o.model);
    auto ev  = GuoEvaluator::load(o.evaluator);
    PF_EXPECT_INPUT(
        ev.config().dim_pose == gen.feature_dim(), (Where{o.evaluator.string(), 0, "config.dim_pose"}),
        "the evaluator reads {} features, the model writes {}", ev.config().dim_pose, gen.feature_dim());
    data::DatasetDir dir(o.data_dir);
    const int unit = ev.config().unit_length, max_len = ev.config().max_motion_length;

    // Clips with a caption and at least Guo's minimum of 40 frames (2 s).
    struct Clip {
        std::string id;
        motion::FeatureFrames features;  // cut to max_len
        std::vector<data::Caption> captions;
    };
    std::vector<Clip> clips;
    for (const auto& id : dir.split_ids(o.split)) {
        auto caps = dir.read_captions(id);
        caps.erase(std::remove_if(caps.begin(), caps.end(), [](const auto& c) { return c.tokens.empty(); }),
                   caps.end());
        auto f = dir.read_features(id);
        if (caps.empty() || f.n_frames < 40) continue;
        if (f.n_frames > max_len) {
            f.n_frames = max_len;
            f.values.resize(static_cast<size_t>(max_len) * f.dim);
        }
        clips.push_back({id, std::move(f), std::move(caps)});
    }
    if (o.max_clips > 0 && static_cast<int>(clips.size()) > o.max_clips) {
        std::vector<Clip> keep;
        for (int i = 0; i < o.max_clips; ++i)
            keep.push_back(std::move(clips[i * clips.size() / o.max_clips]));
        clips = std::move(keep);
    }
    const int N = static_cast<int>(clips.size());
    PF_EXPECT_INPUT(N >= 32, (Where{o.data_dir.string(), 0, o.split}),
                    "{} usable clips (captioned, >= 40 frames): R-precision needs at least one batch of 32",
                    N);
    const int64_t D = ev.config().dim_coemb_hidden;

    torch::NoGradGuard no_grad;
    std::vector<motion::FeatureFrames> real_features;
    for (const auto& c : clips) real_features.push_back(c.features);
    const std::vector<float> real_emb = rows_of(ev.embed_motion(real_features));  // [N, D]

    struct Row {
        std::string name;
        int length;
        std::string mode;
    };
    std::vector<Row> rows = {{"real", 0, ""}};
    for (int L : o.lengths)
        for (const auto& m : o.modes) {
            if (L == 1 && m == "generative" &&
                std::find(o.modes.begin(), o.modes.end(), "repetition") != o.modes.end())
                continue;  // one segment: the two modes are the same motion
            rows.push_back({L == 1 ? "ours" : fmt::format("ours ({}, {}x)", m, L), L, m});
        }
    const int n_settings = static_cast<int>(o.guidance.size() * o.steps.size());
    // Transitions: consecutive clips of one seeded order give the caption pairs.
    PF_EXPECT_INPUT(o.transition_pairs >= 0 && o.transition_loops >= 0, (Where{"", 0, "--transitions"}),
                    "must be >= 0");
    std::vector<std::pair<std::string, std::string>> pairs;
    {
        std::mt19937_64 rng(o.seed * 1000003ULL + 77);
        std::vector<int> order(static_cast<size_t>(N));
        std::iota(order.begin(), order.end(), 0);
        std::shuffle(order.begin(), order.end(), rng);
        for (int i = 0; i + 1 < N && static_cast<int>(pairs.size()) < o.transition_pairs; i += 2)
            pairs.emplace_back(clips[order[i]].captions.front().text,
                               clips[order[i + 1]].captions.front().text);
    }
    TransitionEvalOptions topt;
    topt.steps    = o.steps.front();
    topt.guidance = o.guidance.front();
    topt.loops    = pairs.empty() ? 0 : o.transition_loops;
    topt.seed     = o.seed;
    topt.threads  = o.threads;
    std::optional<phase::PhaseCodec> pae;
    fs::path pae_path = o.pae;
    if (pae_path.empty() && fs::is_directory(o.model)) pae_path = o.model / phase::kPAEModelFile;
    if (!pairs.empty() && !pae_path.empty()) pae.emplace(phase::PhaseCodec::load(pae_path));

    const int64_t total = static_cast<int64_t>(n_settings) * o.replications *
                              (static_cast<int64_t>(rows.size() - 1) * N + o.mm_captions * o.mm_repeats) +
                          (pairs.empty() ? 0 : transition_generations(static_cast<int>(pairs.size()), topt));
    ProgressBar bar("evaluate", total, "motion", o.quiet);

    auto generate = [&](const std::string& text, int n, int L, const std::string& mode, uint64_t seed,
                        double g, int steps, const std::string& clip_id) {
        model::GenerateRequest q;
        q.steps   = steps;
        q.threads = o.threads;
        if (!o.control.empty() && L == 1 && mode == "repetition") {
            bar.advance(1);
            return controlled_features(gen, dir, clip_id, text, n, seed, g, q, o.control);
        }
        if (mode == "generative")
            for (int i = 0; i < L; ++i)
                q.segments.push_back(model::PromptSegment::of(text, n, seed + static_cast<uint64_t>(i), g));
        else
            q.segments.push_back(model::PromptSegment::of(text, L * n, seed, g));
        auto f = gen.generate(q).features;
        // The last clip-length window.
        motion::FeatureFrames w(n, f.dim);
        std::copy(f.row(f.n_frames - n), f.row(f.n_frames - n) + static_cast<size_t>(n) * f.dim,
                  w.values.begin());
        bar.advance(1);
        return w;
    };

    json settings = json::array();
    std::string markdown;
    for (double g : o.guidance)
        for (int steps : o.steps) {
            std::vector<Metrics> acc(rows.size());
            for (int r = 0; r < o.replications; ++r) {
                std::mt19937_64 rng(o.seed * 1000003ULL + static_cast<uint64_t>(r));
                std::vector<int> order(static_cast<size_t>(N));
                std::iota(order.begin(), order.end(), 0);
                std::shuffle(order.begin(), order.end(), rng);
                std::vector<std::string> tagged(static_cast<size_t>(N)), texts(static_cast<size_t>(N));
                for (int i = 0; i < N; ++i) {
                    const auto& caps = clips[order[i]].captions;
                    const auto& c    = caps[std::uniform_int_distribution<size_t>(0, caps.size() - 1)(rng)];
                    std::string t;
                    for (const auto& tok : c.tokens) t += (t.empty() ? "" : " ") + tok;
                    tagged[i] = t;
                    texts[i]  = c.text;
                }
                const std::vector<float> text_emb = rows_of(ev.embed_text(tagged));
                std::vector<float> real_ordered(static_cast<size_t>(N) * D);
                for (int i = 0; i < N; ++i)
                    std::copy_n(real_emb.begin() + static_cast<long>(order[i]) * D, D,
                                real_ordered.begin() + static_cast<long>(i) * D);
                const auto real_stats =
                    activation_statistics(real_emb, static_cast<size_t>(N), static_cast<size_t>(D));
                const int64_t k_div = std::min<int64_t>(300, N - 1);
                const auto first = choose(rng, N, k_div), second = choose(rng, N, k_div);
                for (size_t ri = 0; ri < rows.size(); ++ri) {
                    std::vector<float> motion_emb;
                    if (rows[ri].name == "real") {
                        motion_emb = real_ordered;
                        // FID of real motion: one random half of the split against the other.
                        const size_t h = static_cast<size_t>(N / 2);
                        std::vector<float> a(real_ordered.begin(),
                                             real_ordered.begin() + static_cast<long>(h * D)),
                            b(real_ordered.begin() + static_cast<long>(h * D),
                              real_ordered.begin() + static_cast<long>(2 * h * D));
                        acc[ri].fid.push_back(
                            frechet_distance(activation_statistics(a, h, static_cast<size_t>(D)),
                                             activation_statistics(b, h, static_cast<size_t>(D)))
                                .fid);
                    } else {
                        std::vector<motion::FeatureFrames> fs;
                        for (int i = 0; i < N; ++i) {
                            const int n = (clips[order[i]].features.n_frames / unit) * unit;
                            fs.push_back(generate(texts[i], n, rows[ri].length, rows[ri].mode,
                                                  o.seed + 7919ULL * static_cast<uint64_t>(r * N + i), g,
                                                  steps, clips[order[i]].id));
                        }
                        motion_emb = rows_of(ev.embed_motion(fs));
                        acc[ri].fid.push_back(
                            frechet_distance(real_stats,
                                             activation_statistics(motion_emb, static_cast<size_t>(N),
                                                                   static_cast<size_t>(D)))
                                .fid);
                        // MultiModality: several samples of the first captions.
                        const int C = std::min(o.mm_captions, N), R = o.mm_repeats;
                        if (C > 0 && R >= 2) {
                            std::vector<float> mm;
                            for (int c = 0; c < C; ++c) {
                                std::vector<motion::FeatureFrames> rep;
                                const int n = (clips[order[c]].features.n_frames / unit) * unit;
                                for (int k = 0; k < R; ++k)
                                    rep.push_back(
                                        generate(texts[c], n, rows[ri].length, rows[ri].mode,
                                                 o.seed + 104729ULL * static_cast<uint64_t>(k + 1) + c, g,
                                                 steps, clips[order[c]].id));
                                auto e = rows_of(ev.embed_motion(rep));
                                mm.insert(mm.end(), e.begin(), e.end());
                            }
                            const auto f1 = choose(rng, R, R / 2), f2 = choose(rng, R, R / 2);
                            acc[ri].multimodality.push_back(multimodality(mm, static_cast<size_t>(C),
                                                                          static_cast<size_t>(R),
                                                                          static_cast<size_t>(D), f1, f2));
                        }
                    }
                    const auto ms =
                        matching_score(text_emb, motion_emb, static_cast<size_t>(N), static_cast<size_t>(D));
                    acc[ri].top1.push_back(ms.r_precision[0]);
                    acc[ri].top2.push_back(ms.r_precision[1]);
                    acc[ri].top3.push_back(ms.r_precision[2]);
                    acc[ri].mm_dist.push_back(ms.mm_dist);
                    acc[ri].diversity.push_back(
                        diversity(motion_emb, static_cast<size_t>(N), static_cast<size_t>(D), first, second));
                }
            }
            json table = json::array();
            markdown += fmt::format("\n### guidance {:g}, DDIM {} steps{}\n\n", g, steps,
                                    o.control.empty() ? "" : ", control: " + o.control);
            markdown += "| | R-Precision top 1 | top 2 | top 3 | FID | MM-Dist | Diversity | MModality |\n";
            markdown += "|---|---|---|---|---|---|---|---|\n";
            for (size_t ri = 0; ri < rows.size(); ++ri) {
                const auto& a = acc[ri];
                json row      = {{"row", rows[ri].name},
                                 {"length", rows[ri].length},
                                 {"mode", rows[ri].mode},
                                 {"R_precision_top1", mean_ci(a.top1)},
                                 {"R_precision_top2", mean_ci(a.top2)},
                                 {"R_precision_top3", mean_ci(a.top3)},
                                 {"FID", mean_ci(a.fid)},
                                 {"MM_Dist", mean_ci(a.mm_dist)},
                                 {"Diversity", mean_ci(a.diversity)},
                                 {"MultiModality", mean_ci(a.multimodality)}};
                markdown += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", rows[ri].name,
                                        cell(row["R_precision_top1"], 3), cell(row["R_precision_top2"], 3),
                                        cell(row["R_precision_top3"], 3), cell(row["FID"], 3),
                                        cell(row["MM_Dist"], 3), cell(row["Diversity"], 3),
                                        cell(row["MultiModality"], 3));
                table.push_back(row);
            }
            settings.push_back({{"guidance", g}, {"steps", steps}, {"control", o.control}, {"rows", table}});
        }
    json transitions;
    if (!pairs.empty()) {
        RealTakes real;
        for (const auto& id : dir.split_ids(o.split)) {
            real.features.push_back(dir.read_features(id));
            real.joints.push_back(dir.read_joints(id));
        }
        transitions = evaluate_transitions(gen, pae ? &*pae : nullptr, pairs, real, topt, bar);
        transitions["config"]["pae"] = pae ? json(pae_path.string()) : json(nullptr);
        markdown += transition_markdown(transitions);
    }
    bar.finish();
    json report = {{"model", {{"name", gen.info().name}, {"sha256", gen.info().digest}}},
                   {"evaluator", o.evaluator.string()},
                   {"data", {{"dir", o.data_dir.string()}, {"split", o.split}, {"clips", N}}},
                   {"protocol",
                    {{"replications", o.replications},
                     {"batch_size", 32},
                     {"diversity_pairs", std::min(300, N - 1)},
                     {"mm_captions", std::min(o.mm_captions, N)},
                     {"mm_repeats", o.mm_repeats},
                     {"mm_pairs", o.mm_repeats / 2},
                     {"seed", o.seed}}},
                   {"settings", settings},
                   {"transitions", transitions}};
    return {report.dump(1), markdown};
}

}  // namespace phasefusion::eval
