#include "eval/composition_report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.h"
#include "core/progress.h"
#include "data/dataset_dir.h"
#include "eval/join_metrics.h"
#include "eval/motion_smoothness.h"
#include "model/text_to_motion.h"
#include "motion/hml_layout.h"

namespace phasefusion::eval {
namespace {
using motion::FeatureFrames;
using motion::JointPositions;
using nlohmann::json;

constexpr double kMm = 1000.0;

// Root-relative pose of a feature frame in its heading frame: ric joints plus the root's height.
double ric_distance(const FeatureFrames& a, int ta, const FeatureFrames& b, int tb) {
    const motion::HmlLayout L(22);
    const float *ra = a.row(ta), *rb = b.row(tb);
    double sum = std::abs(ra[L.root_y.begin] - rb[L.root_y.begin]);
    for (int j = 0; j < 21; ++j) {
        const int c = L.ric.begin + 3 * j;
        sum += std::hypot(ra[c] - rb[c], ra[c + 1] - rb[c + 1], ra[c + 2] - rb[c + 2]);
    }
    return sum / 22;
}

// Mean over frames [from, to) of a of the nearest frame of b (phase-free "is this the same motion").
double nearest_frame_distance(const FeatureFrames& a, int from, int to, const FeatureFrames& b) {
    double sum = 0;
    for (int t = from; t < to; ++t) {
        double best = std::numeric_limits<double>::infinity();
        for (int u = 0; u < b.n_frames; ++u) best = std::min(best, ric_distance(a, t, b, u));
        sum += best;
    }
    return sum / std::max(1, to - from);
}

// Frames per cycle from the autocorrelation of the root-relative pose over [from, to): the first
// lag past the first dip whose correlation is within 10 % of the best.
double cadence_frames(const FeatureFrames& f, int from, int to) {
    const motion::HmlLayout L(22);
    const int n = to - from, C = L.ric.size;
    if (n < 8) return 0;
    std::vector<double> mean(C, 0);
    for (int t = from; t < to; ++t)
        for (int c = 0; c < C; ++c) mean[c] += f.row(t)[L.ric.begin + c] / static_cast<double>(n);
    auto corr = [&](int lag) {
        double s = 0, s0 = 0;
        for (int t = from; t + lag < to; ++t)
            for (int c = 0; c < C; ++c) {
                const double x = f.row(t)[L.ric.begin + c] - mean[c],
                             y = f.row(t + lag)[L.ric.begin + c] - mean[c];
                s += x * y;
                s0 += x * x;
            }
        return s0 > 0 ? s / s0 : 0.0;
    };
    std::vector<double> r(n / 2 + 1);
    for (int lag = 1; lag <= n / 2; ++lag) r[lag] = corr(lag);
    int dip = 1;
    while (dip < n / 2 && r[dip + 1] < r[dip]) ++dip;
    double best = -1;
    for (int lag = dip; lag <= n / 2; ++lag) best = std::max(best, r[lag]);
    for (int lag = dip; lag <= n / 2; ++lag)
        if (r[lag] >= best - 0.1 * std::abs(best) && (lag == n / 2 || r[lag] >= r[lag + 1])) {
            // Parabolic refinement around the peak.
            if (lag > 1 && lag < n / 2) {
                const double a = r[lag - 1], b = r[lag], c = r[lag + 1], d = a - 2 * b + c;
                if (d < 0) return lag + 0.5 * (a - c) / d;
            }
            return lag;
        }
    return 0;
}

// A set of joins and how far each join's second segment strays from its prompt alone.
struct JoinStats {
    JoinSet joins;
    std::vector<double> stray_mm;
};

json summarize(const JoinStats& s, double gt_level) {
    json j                    = summarize_joins(s.joins, gt_level);
    j["stray_from_prompt_mm"] = s.stray_mm.empty() ? json(nullptr) : json(mean_of(s.stray_mm));
    return j;
}

}  // namespace

std::string composition_report(const CompositionReportOptions& o) {
    PF_EXPECT_INPUT(o.seeds >= 1, (Where{"", 0, "--seeds"}), "must be >= 1");
    auto gen = model::TextToMotion::load(o.model);
    data::DatasetDir dir(o.data_dir);
    const auto ids = dir.split_ids(o.split);
    PF_EXPECT_INPUT(!ids.empty(), (Where{o.data_dir.string(), 0, o.split}), "no clips in the split");
    const int W = o.jerk_window;
    json report;
    report["model"]  = {{"name", gen.info().name}, {"sha256", gen.info().digest}};
    report["data"]   = {{"dir", o.data_dir.string()}, {"split", o.split}, {"clips", ids.size()}};
    report["config"] = {{"seeds", o.seeds},
                        {"steps", o.steps},
                        {"jerk_window_frames", W},
                        {"fps", 20},
                        {"default_blend_frames", model::kDefaultBlendFrames}};

    // Real motion: the jerk level of every frame (AUJ's reference) and joins in the middle of clips.
    std::vector<JointPositions> real_clips;
    for (const auto& id : ids) real_clips.push_back(dir.read_joints(id));
    const RealJoins real_set     = real_joins(real_clips, W);
    const double gt_level        = real_set.jerk_level;
    report["real"]               = summarize_joins(real_set.joins, gt_level);
    report["real"]["jerk_level"] = gt_level;

    const std::vector<std::pair<std::string, std::string>> pairs = {
        {"a person walks forward", "a person jumps"},
        {"a person runs", "someone waves with the right arm"},
        {"a person walks forward", "a person kicks"},
        {"someone waves with both hands", "a person walks backward"},
        {"a person bows", "a person runs"}};
    const int seg_frames = 80;
    struct Variant {
        std::string name;
        bool join_pose;
        int blend;
        double pose_guidance;
    };
    // Every pairing of how a join is conditioned with how long it is blended.
    std::vector<Variant> variants;
    for (int blend : {0, 4, 10, 20, 30, 45}) {
        variants.push_back({fmt::format("no pose, blend {}", blend), false, blend, -1});
        for (double pg : {0.5, 1.0})
            variants.push_back({fmt::format("pose guidance {:g}, blend {}", pg, blend), true, blend, pg});
        variants.push_back({fmt::format("pose guidance paper, blend {}", blend), true, blend, -1});
    }
    report["defaults"] = {{"blend_frames", model::kDefaultBlendFrames},
                          {"pose_guidance", model::GenerateRequest{}.pose_guidance}};

    const int n_gen = static_cast<int>(pairs.size()) * o.seeds * (static_cast<int>(variants.size()) + 1) +
                      10 * 3 + 5 * 2 + 4 + 3;
    ProgressBar bar("eval-compose", n_gen, "motion", o.quiet);
    auto base_request = [&]() {
        model::GenerateRequest q;
        q.steps   = o.steps;
        q.threads = o.threads;
        return q;
    };

    json transitions = json::object();
    JoinStats unjoined{JoinSet(W), {}};
    std::vector<JoinStats> per_variant(variants.size(), JoinStats{JoinSet(W), {}});
    for (size_t p = 0; p < pairs.size(); ++p)
        for (int s = 0; s < o.seeds; ++s) {
            // The second prompt alone, same seed: what "staying on the prompt" is measured against.
            auto alone     = base_request();
            alone.segments = {
                model::PromptSegment::of(pairs[p].second, seg_frames, static_cast<uint64_t>(s + 1))};
            const auto alone_m      = gen.generate(alone);
            const FeatureFrames ref = alone_m.features;
            // Generated motion with no join: its jerk at the same place, the level a join is judged against.
            unjoined.joins.add(alone_m.joints, seg_frames / 2);
            bar.advance(1);
            for (size_t v = 0; v < variants.size(); ++v) {
                auto q     = base_request();
                q.segments = {
                    model::PromptSegment::of(pairs[p].first, seg_frames, static_cast<uint64_t>(s)),
                    model::PromptSegment::of(pairs[p].second, seg_frames, static_cast<uint64_t>(s + 1))};
                q.join_pose     = variants[v].join_pose;
                q.blend_frames  = variants[v].blend;
                q.pose_guidance = variants[v].pose_guidance;
                const auto m    = gen.generate(q);
                const int join  = seg_frames;
                auto& st        = per_variant[v];
                st.joins.add(m.joints, join);
                st.stray_mm.push_back(
                    nearest_frame_distance(m.features, join + variants[v].blend, 2 * seg_frames, ref) * kMm);
                bar.advance(1);
            }
        }
    for (size_t v = 0; v < variants.size(); ++v) {
        transitions[variants[v].name]                  = summarize(per_variant[v], gt_level);
        transitions[variants[v].name]["join_pose"]     = variants[v].join_pose;
        transitions[variants[v].name]["blend_frames"]  = variants[v].blend;
        transitions[variants[v].name]["pose_guidance"] = variants[v].pose_guidance;
    }
    json pair_list = json::array();
    for (const auto& [a, b] : pairs) pair_list.push_back({a, b});
    report["transitions"] = {{"pairs", pair_list},
                             {"segment_frames", seg_frames},
                             {"variants", transitions},
                             {"generated_without_join", summarize(unjoined, gt_level)}};

    // Start poses: 10 real poses (the middle frame of clips spread over the split).
    const std::vector<std::string> prompts = {"a person walks forward", "a person runs", "a person jumps",
                                              "someone waves with the right arm", "a person kicks"};
    json poses                             = json::array();
    std::vector<double> with_pose, with_paper, without_pose;
    for (int i = 0; i < 10; ++i) {
        const auto& id         = ids[(static_cast<size_t>(i) * ids.size()) / 10];
        const FeatureFrames fr = dir.read_features(id);
        const int t            = fr.n_frames / 2;
        const std::vector<float> pose(fr.row(t), fr.row(t) + fr.dim);
        FeatureFrames given(1, fr.dim);
        std::copy(pose.begin(), pose.end(), given.values.begin());
        auto q     = base_request();
        q.segments = {
            model::PromptSegment::of(prompts[i % prompts.size()], seg_frames, static_cast<uint64_t>(i))};
        const auto a          = gen.generate(q);
        q.start_pose          = pose;
        const auto c          = gen.generate(q);  // the default: the paper's weight for a given pose
        q.start_pose_guidance = model::kDefaultPoseGuidance;
        const auto b          = gen.generate(q);  // the weight joins use
        bar.advance(3);
        const double d_with    = ric_distance(b.features, 0, given, 0) * kMm;
        const double d_paper   = ric_distance(c.features, 0, given, 0) * kMm;
        const double d_without = ric_distance(a.features, 0, given, 0) * kMm;
        with_pose.push_back(d_with);
        with_paper.push_back(d_paper);
        without_pose.push_back(d_without);
        poses.push_back({{"clip", id},
                         {"frame", t},
                         {"prompt", prompts[i % prompts.size()]},
                         {"first_frame_mm_with_pose", d_paper},
                         {"first_frame_mm_with_pose_guidance_0.5", d_with},
                         {"first_frame_mm_without_pose", d_without}});
    }
    report["start_pose"] = {{"pairs", poses},
                            {"mean_mm_with_pose", mean_of(with_paper)},
                            {"mean_mm_with_pose_guidance_0.5", mean_of(with_pose)},
                            {"mean_mm_without_pose", mean_of(without_pose)}};

    // Loops.
    json loops = json::array();
    for (const auto& text : prompts)
        for (bool in_place : {false, true}) {
            auto q         = base_request();
            q.segments     = {model::PromptSegment::of(text, 60, 0)};
            q.loop         = true;
            q.in_place     = in_place;
            const auto m   = gen.generate(q);
            const auto all = motion::concat_frames(m.joints, m.loop_next);
            const int N    = m.joints.n_frames;
            double max_xz  = 0;
            for (int t = 0; t <= N; ++t)
                max_xz = std::max(max_xz, std::hypot(all.at(t, 0).x, all.at(t, 0).z));
            loops.push_back({{"prompt", text},
                             {"in_place", in_place},
                             {"frames", N},
                             {"cycles", m.loop_cycles},
                             {"seam_error_mm", loop_seam_error(all) * kMm},
                             {"seam_step_mm", join_step(all, N) * kMm},
                             {"median_step_mm", median_frame_step(all) * kMm},
                             {"drift_per_cycle_m",
                              std::hypot(all.at(N, 0).x - all.at(0, 0).x, all.at(N, 0).z - all.at(0, 0).z) /
                                  std::max(1, m.loop_cycles)},
                             {"max_root_xz_m", max_xz}});
            bar.advance(1);
        }
    report["loops"] = loops;

    // fps: the same request at 20, 30 and 60 fps.
    {
        json fps = json::object();
        std::vector<model::GeneratedMotion> ms;
        for (double rate : {20.0, 30.0, 60.0, 24.0}) {
            auto q     = base_request();
            q.segments = {model::PromptSegment::of("a person walks forward", static_cast<int>(6 * rate), 0)};
            q.fps      = rate;
            ms.push_back(gen.generate(q));
            bar.advance(1);
            fps[fmt::format("{:g}", rate)] = {{"frames", ms.back().joints.n_frames},
                                              {"root_m_per_s", root_speed(ms.back().joints, rate)}};
        }
        // Shared instants: 60-fps frame 3j is 20-fps frame j; 30-fps frame 2j is 60-fps frame 4j... use 20.
        std::vector<double> d60, d30, r60;
        for (int j = 0; j < ms[0].joints.n_frames; ++j) {
            if (3 * j < ms[2].joints.n_frames) {
                d60.push_back(pose_distance(ms[2].joints, 3 * j, ms[0].joints, j));
                r60.push_back(ric_distance(ms[2].features, 3 * j, ms[0].features, j));
            }
            if (j % 2 == 0 && 3 * j / 2 < ms[1].joints.n_frames)
                d30.push_back(pose_distance(ms[1].joints, 3 * j / 2, ms[0].joints, j));
        }
        fps["shared_instants_60_vs_20_mm"]               = {{"mean", mean_of(d60) * kMm},
                                                            {"max", *std::max_element(d60.begin(), d60.end()) * kMm}};
        fps["shared_instants_60_vs_20_root_relative_mm"] = {
            {"mean", mean_of(r60) * kMm}, {"max", *std::max_element(r60.begin(), r60.end()) * kMm}};
        fps["shared_instants_30_vs_20_mm"] = {{"mean", mean_of(d30) * kMm},
                                              {"max", *std::max_element(d30.begin(), d30.end()) * kMm}};
        report["fps"]                      = fps;
    }

    // Tempo: cadence from the motion itself, over the periodic part of the grid.
    json tempo          = json::array();
    double cadence_at_1 = 0;
    for (double x : {1.0, 0.5, 2.0}) {
        auto q         = base_request();
        q.segments     = {model::PromptSegment::of("a person walks forward", 160, 0)};
        q.tempo        = x;
        const auto m   = gen.generate(q);
        const auto& g  = m.segments.front().grid;
        const int from = static_cast<int>(std::ceil(g.ts / x));
        const int to   = std::min(static_cast<int>(std::floor(g.te / x)) + 1, m.features.n_frames);
        const double c = cadence_frames(m.features, from, to);
        if (x == 1.0) cadence_at_1 = c;
        tempo.push_back({{"tempo", x},
                         {"primary_period_model_frames", g.period},
                         {"measured_frames_per_cycle", c},
                         {"expected_frames_per_cycle", cadence_at_1 / x},
                         {"root_m_per_s", root_speed(m.joints, 20.0)}});
        bar.advance(1);
    }
    report["tempo"] = tempo;
    bar.finish();
    return report.dump(1);
}

}  // namespace phasefusion::eval
