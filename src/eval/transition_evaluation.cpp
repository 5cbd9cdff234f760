#include "eval/transition_evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "eval/foot_metrics.h"
#include "eval/join_metrics.h"
#include "eval/motion_smoothness.h"
#include "eval/pae_reconstruction_error.h"
#include "model/text_to_motion.h"
#include "motion/hml_skeleton.h"
#include "phase/phase_codec.h"
#include "rig/foot_contacts.h"

namespace phasefusion::eval {
namespace {
using motion::FeatureFrames;
using motion::JointPositions;
using nlohmann::json;

constexpr double kMm         = 1000.0;
const std::vector<int> kFeet = {10, 11};  // HumanML3D / SMPL feet, as GMD's skating ratio

FeatureFrames feature_window(const FeatureFrames& f, int from, int to) {
    FeatureFrames w(to - from, f.dim);
    std::copy(f.row(from), f.row(from) + static_cast<size_t>(to - from) * f.dim, w.values.begin());
    return w;
}

// What is measured at each join of one way of joining (or of real takes).
struct JoinRow {
    std::string name;
    int blend            = 0;
    bool join_pose       = false;
    double pose_guidance = -1;
    JoinSet joins;
    std::vector<std::vector<double>> pae_curves;  // per join, [pae window] metres
    std::vector<double> skating_window, skating_whole;
    // The clean-up's measures (eval/foot_metrics.h), contacts as the features say.
    std::vector<double> contact_speed, bone_spread, below;

    // A row with nothing measured yet, joins over a `window`-frame jerk window.
    static JoinRow of(std::string name, int blend, bool join_pose, double pose_guidance, int window) {
        JoinRow r;
        r.name          = std::move(name);
        r.blend         = blend;
        r.join_pose     = join_pose;
        r.pose_guidance = pose_guidance;
        r.joins         = JoinSet(window);
        return r;
    }
};

void measure(JoinRow& row, const FeatureFrames& features, const JointPositions& joints, int join,
             const phase::PhaseCodec* pae, int jerk_window) {
    row.joins.add(joints, join);
    const int h = jerk_window / 2;
    row.skating_window.push_back(foot_skating_ratio(
        motion::joint_frames(joints, std::max(0, join - h), std::min(joints.n_frames, join + h)), kFeet));
    row.skating_whole.push_back(foot_skating_ratio(joints, kFeet));
    if (joints.n_joints == 22 && features.n_frames == joints.n_frames) {
        row.contact_speed.push_back(
            contact_foot_speed(joints, rig::contacts_from_features(features).on, 20.0));
        row.bone_spread.push_back(bone_length_spread(joints, motion::t2m_skeleton().parents) * kMm);
        row.below.push_back(below_floor(joints) * kMm);
    }
    if (pae) {
        const int W = pae->config().window_frames, from = join - W / 2;
        if (from >= 0 && from + W <= features.n_frames)
            row.pae_curves.push_back(
                pae_reconstruction_error(*pae, feature_window(features, from, from + W)));
    }
}

json summary(const JoinRow& row, double gt_level) {
    json j                   = summarize_joins(row.joins, gt_level);
    j["row"]                 = row.name;
    j["foot_skating_window"] = mean_of(row.skating_window);
    j["foot_skating_whole"]  = mean_of(row.skating_whole);
    auto mean_or_null        = [](const std::vector<double>& v) {
        return v.empty() ? json(nullptr) : json(mean_of(v));
    };
    j["contact_foot_speed_mps"] = mean_or_null(row.contact_speed);
    j["bone_length_spread_mm"]  = mean_or_null(row.bone_spread);
    j["below_floor_mm"]         = mean_or_null(row.below);
    if (row.name != "real") {
        j["blend_frames"] = row.blend;
        j["start_pose"]   = row.join_pose;
        j["pose_guidance"] =
            row.join_pose ? (row.pose_guidance < 0 ? json("text guidance (paper)") : json(row.pose_guidance))
                          : json(nullptr);
    }
    if (row.pae_curves.empty()) {
        j["pae_error_mm"] = nullptr;
        return j;
    }
    const size_t W = row.pae_curves.front().size();
    std::vector<double> curve(W, 0.0);
    for (const auto& c : row.pae_curves)
        for (size_t t = 0; t < W; ++t) curve[t] += c[t] * kMm / static_cast<double>(row.pae_curves.size());
    j["pae_joins"]          = row.pae_curves.size();
    j["pae_error_mm"]       = mean_of(curve);
    j["pae_error_curve_mm"] = curve;  // frame 0 = W/2 frames before the join
    // Around the join itself: the 10 frames nearest it.
    j["pae_error_at_join_mm"] = mean_of(std::vector<double>(curve.begin() + static_cast<long>(W / 2 - 5),
                                                            curve.begin() + static_cast<long>(W / 2 + 5)));
    return j;
}

}  // namespace

int transition_generations(int n_pairs, const TransitionEvalOptions& o) {
    return 4 * n_pairs + o.loops;
}

json evaluate_transitions(const model::TextToMotion& gen, const phase::PhaseCodec* pae,
                          const std::vector<std::pair<std::string, std::string>>& pairs,
                          const RealTakes& real, const TransitionEvalOptions& o, ProgressBar& bar) {
    PF_EXPECT_INPUT(!pairs.empty(), (Where{"", 0, "--transitions"}), "no caption pairs to join");
    PF_EXPECT_INPUT(o.jerk_window >= 4 && o.segment_frames >= o.jerk_window, (Where{"", 0, "jerk_window"}),
                    "needs 4 <= jerk window ({}) <= segment frames ({})", o.jerk_window, o.segment_frames);
    PF_CHECK(real.features.size() == real.joints.size(), "real takes: features and joints differ in count");
    const int W = o.jerk_window;

    // Real joins: the middle of each take long enough for the jerk window (and, for the PAE column,
    // its window; shorter takes have no PAE entry).
    std::vector<JointPositions> long_enough;
    JoinRow real_row = JoinRow::of("real", 0, false, -1, W);
    for (size_t i = 0; i < real.joints.size(); ++i) {
        const auto& j = real.joints[i];
        if (j.n_frames < W + 4) continue;
        long_enough.push_back(j);
        measure(real_row, real.features[i], j, j.n_frames / 2, pae, W);
    }
    PF_EXPECT_INPUT(!long_enough.empty(), (Where{"", 0, "split"}), "no real take of >= {} frames", W + 4);
    const double gt_level = real_joins(long_enough, W).jerk_level;

    std::vector<JoinRow> ways = {
        JoinRow::of("cut, no start pose", 0, false, -1, W),
        JoinRow::of("cut, start pose (paper's guidance)", 0, true, -1, W),
        JoinRow::of(fmt::format("blend {}, no start pose", model::kDefaultBlendFrames),
                    model::kDefaultBlendFrames, false, -1, W),
        JoinRow::of(fmt::format("blend {}, start pose, pose guidance {:g} (default)",
                                model::kDefaultBlendFrames, model::kDefaultPoseGuidance),
                    model::kDefaultBlendFrames, true, model::kDefaultPoseGuidance, W)};
    // The same motion before the clean-up, measured beside each way (its "raw" entry).
    std::vector<JoinRow> raw_ways;
    for (const auto& way : ways)
        raw_ways.push_back(JoinRow::of(way.name + " (raw)", way.blend, way.join_pose, way.pose_guidance, W));
    const int n = o.segment_frames;
    for (size_t p = 0; p < pairs.size(); ++p)
        for (size_t k = 0; k < ways.size(); ++k) {
            auto& way = ways[k];
            model::GenerateRequest q;
            q.steps         = o.steps;
            q.threads       = o.threads;
            q.segments      = {model::PromptSegment::of(pairs[p].first, n, o.seed + 2 * p, o.guidance),
                               model::PromptSegment::of(pairs[p].second, n, o.seed + 2 * p + 1, o.guidance)};
            q.blend_frames  = way.blend;
            q.join_pose     = way.join_pose;
            q.pose_guidance = way.pose_guidance;
            const auto m    = gen.generate(q);
            measure(way, m.features, m.joints, n, pae, W);
            if (!m.raw_joints.xyz.empty()) measure(raw_ways[k], m.features, m.raw_joints, n, nullptr, W);
            bar.advance(1);
        }

    json rows = json::array({summary(real_row, gt_level)});
    for (size_t k = 0; k < ways.size(); ++k) {
        json row = summary(ways[k], gt_level);
        if (raw_ways[k].joins.size() > 0) row["raw"] = summary(raw_ways[k], gt_level);
        rows.push_back(row);
    }

    // Loops: the seam (the last frame into the first of the next cycle) against a real frame step.
    std::vector<double> seam, seam_step, real_step;
    for (int i = 0; i < o.loops; ++i) {
        model::GenerateRequest q;
        q.steps      = o.steps;
        q.threads    = o.threads;
        q.loop       = true;
        q.segments   = {model::PromptSegment::of(pairs[static_cast<size_t>(i) % pairs.size()].first, n,
                                                 o.seed + 7919ULL + static_cast<uint64_t>(i), o.guidance)};
        const auto m = gen.generate(q);
        const JointPositions all = motion::concat_frames(m.joints, m.loop_next);
        seam.push_back(loop_seam_error(all) * kMm);
        seam_step.push_back(join_step(all, m.joints.n_frames) * kMm);
        bar.advance(1);
    }
    for (const auto& j : long_enough) real_step.push_back(median_frame_step(j) * kMm);

    return {{"config",
             {{"segment_frames", n},
              {"jerk_window_frames", W},
              {"fps", 20},
              {"steps", o.steps},
              {"guidance", o.guidance},
              {"pairs", pairs.size()},
              {"real_takes", long_enough.size()},
              {"real_jerk_level", gt_level},
              {"pae_window_frames", pae ? json(pae->config().window_frames) : json(nullptr)},
              {"foot_joints", kFeet},
              {"foot_skating", "GMD's ratio: foot below 0.05 m, moving > 0.025 m/frame (0.5 m/s)"}}},
            {"rows", rows},
            {"loops",
             {{"loops", o.loops},
              {"frames", n},
              {"seam_error_mm", o.loops ? json(mean_of(seam)) : json(nullptr)},
              {"seam_step_mm", o.loops ? json(mean_of(seam_step)) : json(nullptr)},
              {"real_median_frame_step_mm", mean_of(real_step)}}}};
}

std::string transition_markdown(const json& t) {
    auto num = [](const json& v, int digits) {
        return v.is_null() ? std::string("-") : fmt::format("{:.{}f}", v.get<double>(), digits);
    };
    std::string md = fmt::format(
        "\n### Transitions ({} caption pairs, {} frames a side, 20 fps; jerk window {} frames, real jerk "
        "level {:.4f})\n\n",
        t["config"]["pairs"].get<int>(), t["config"]["segment_frames"].get<int>(),
        t["config"]["jerk_window_frames"].get<int>(), t["config"]["real_jerk_level"].get<double>());
    md +=
        "| join | joins | step (mm) | step / median step | PJ | AUJ | PAE recon (mm) | PAE recon at join "
        "(mm) | "
        "foot skating (window) | foot skating (whole) | contact-foot speed (m/s) | bone-length spread (mm) | "
        "below floor (mm) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    auto line = [&](const json& r, const std::string& name) {
        const json none;
        return fmt::format(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", name,
            r["joins"].get<int>(), num(r["join_step_mm"], 1), num(r["join_step_over_median_step"], 2),
            num(r["peak_jerk"], 4), num(r["area_under_jerk"], 3), num(r.value("pae_error_mm", none), 1),
            num(r.value("pae_error_at_join_mm", none), 1), num(r["foot_skating_window"], 3),
            num(r["foot_skating_whole"], 3), num(r.value("contact_foot_speed_mps", none), 3),
            num(r.value("bone_length_spread_mm", none), 1), num(r.value("below_floor_mm", none), 1));
    };
    for (const auto& r : t["rows"]) {
        const std::string name = r["row"].get<std::string>();
        md += line(r, r.contains("raw") ? name + " (cleaned)" : name);
        if (r.contains("raw")) md += line(r["raw"], name + " (raw)");
    }
    const auto& l = t["loops"];
    if (l["loops"].get<int>() > 0)
        md += fmt::format(
            "\nLoops ({} captions, {} frames): seam error {} mm, seam step {} mm; a real frame step "
            "(median) is {} mm.\n",
            l["loops"].get<int>(), l["frames"].get<int>(), num(l["seam_error_mm"], 1),
            num(l["seam_step_mm"], 1), num(l["real_median_frame_step_mm"], 1));
    return md;
}

}  // namespace phasefusion::eval
