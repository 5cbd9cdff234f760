#include "eval/generation_report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/progress.h"
#include "data/dataset_dir.h"
#include "eval/nearest_clip.h"
#include "model/text_to_motion.h"
#include "motion/facing.h"
#include "motion/hml_layout.h"
#include "phase/pae_data.h"
#include "phase/phase_codec.h"

namespace phasefusion::eval {
using nlohmann::json;

namespace {

struct RootStats {
    double heading_deg_per_10s = 0, speed_mps = 0;
};

RootStats root_stats(const std::vector<double>& xyz, int T, int J, double fps) {
    RootStats r;
    if (T < 2) return r;
    auto a                = motion::facing_angles(xyz, T, J);
    r.heading_deg_per_10s = (a.back() - a.front()) * 180 / M_PI * (10 * fps) / (T - 1);
    double path           = 0;
    for (int t = 1; t < T; ++t) {
        const double dx = xyz[static_cast<size_t>(t) * J * 3] - xyz[static_cast<size_t>(t - 1) * J * 3];
        const double dz =
            xyz[static_cast<size_t>(t) * J * 3 + 2] - xyz[static_cast<size_t>(t - 1) * J * 3 + 2];
        path += std::hypot(dx, dz);
    }
    r.speed_mps = path / ((T - 1) / fps);
    return r;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string generation_report(const GenerationReportOptions& o) {
    auto gen = model::TextToMotion::load(o.model);
    data::DatasetDir dir(o.data_dir);
    const auto ids   = dir.split_ids(o.split);
    const double fps = 20.0;

    // Labels in first-seen order, with their clips.
    std::vector<std::string> labels;
    std::map<std::string, std::vector<std::string>> clips_of;
    std::map<std::string, std::string> label_of;
    for (const auto& id : ids) {
        auto caps = dir.read_captions(id);
        if (caps.empty()) continue;
        const std::string& label = caps.front().text;
        if (!clips_of.count(label)) labels.push_back(label);
        clips_of[label].push_back(id);
        label_of[id] = label;
    }
    if (o.max_labels > 0 && static_cast<int>(labels.size()) > o.max_labels) {
        std::vector<std::string> spread;
        for (int i = 0; i < o.max_labels; ++i) spread.push_back(labels[i * labels.size() / o.max_labels]);
        labels = spread;
    }

    // The training windows' timing (best segment of each window), per label.
    const auto& codec = gen.codec();
    phase::PAEData windows(dir, o.split, codec.config(), codec.mean(), codec.std(), false);
    std::map<std::string, std::vector<double>> periods, leads_in, leads_out;
    for (const auto& w : windows.windows()) {
        if (w.pool.empty()) continue;
        const std::string& label = label_of[windows.ids()[w.clip]];
        const auto& s            = w.pool.front();
        periods[label].push_back(s.te - s.ts);
        leads_in[label].push_back(s.ts);
        leads_out[label].push_back(w.length - 1 - s.te);
    }

    const motion::HmlLayout layout(22);
    std::map<std::string, std::vector<float>> real_ric;
    std::map<std::string, int> real_T;
    for (const auto& id : ids) {
        auto f       = dir.read_features(id);
        real_ric[id] = ric_rows(f, layout);
        real_T[id]   = f.n_frames;
    }

    ProgressBar bar("eval-generate", static_cast<int64_t>(labels.size() * o.seeds + o.prompts.size()),
                    "motion", o.quiet);
    json rows = json::array();
    std::vector<double> all_gen_heading, all_real_heading;
    for (const auto& label : labels) {
        json real = json::array();
        std::vector<double> rh, rs;
        for (const auto& id : clips_of[label]) {
            auto j  = dir.read_joints(id);
            auto st = root_stats(j.xyz, j.n_frames, j.n_joints, fps);
            rh.push_back(st.heading_deg_per_10s);
            rs.push_back(st.speed_mps);
        }
        std::vector<double> gh, gs;
        auto q                 = model::GenerateRequest::single(label, o.n_frames);
        q.segments[0].guidance = o.guidance;
        q.steps                = o.steps;
        q.threads              = o.threads;
        compose::SegmentTiming predicted;
        for (int k = 0; k < o.seeds; ++k) {
            q.segments[0].seed = o.seed + static_cast<uint64_t>(k);
            auto m             = gen.generate(q);
            auto st            = root_stats(m.joints.xyz, m.joints.n_frames, m.joints.n_joints, fps);
            gh.push_back(st.heading_deg_per_10s);
            gs.push_back(st.speed_mps);
            predicted = m.segments.front().predicted;
            bar.advance(1);
        }
        auto mean = [](const std::vector<double>& v) {
            double s = 0;
            for (double x : v) s += x;
            return v.empty() ? 0.0 : s / static_cast<double>(v.size());
        };
        rows.push_back({{"label", label},
                        {"n_clips", clips_of[label].size()},
                        {"n_windows", periods[label].size()},
                        {"timing_data_median",
                         {{"period", median(periods[label])},
                          {"lead_in", median(leads_in[label])},
                          {"lead_out", median(leads_out[label])}}},
                        {"timing_predicted",
                         {{"period", predicted.period},
                          {"lead_in", predicted.lead_in},
                          {"lead_out", predicted.lead_out}}},
                        {"real",
                         {{"heading_deg_per_10s", rh},
                          {"speed_mps", rs},
                          {"heading_mean", mean(rh)},
                          {"speed_mean", mean(rs)}}},
                        {"generated",
                         {{"heading_deg_per_10s", gh},
                          {"speed_mps", gs},
                          {"heading_mean", mean(gh)},
                          {"speed_mean", mean(gs)}}}});
    }

    json prompts = json::array();
    for (const auto& text : o.prompts) {
        auto q                 = model::GenerateRequest::single(text, 196, o.seed);
        q.segments[0].guidance = o.guidance;
        q.steps                = o.steps;
        q.threads              = o.threads;
        auto m                 = gen.generate(q);
        auto g                 = ric_rows(m.features, layout);
        std::string best_id;
        double best = 1e30;
        for (const auto& id : ids) {
            const double d = aligned_distance(g, m.features.n_frames, real_ric[id], real_T[id],
                                              layout.ric.size / 3, o.window, QueryFrames::Middle);
            if (d < best) best = d, best_id = id;
        }
        prompts.push_back({{"text", text},
                           {"unknown_words", gen.unknown_words(text)},
                           {"nearest_clip", best_id},
                           {"nearest_label", label_of[best_id]},
                           {"distance_mm", best * 1000},
                           {"timing_predicted",
                            {{"period", m.segments.front().predicted.period},
                             {"lead_in", m.segments.front().predicted.lead_in},
                             {"lead_out", m.segments.front().predicted.lead_out}}}});
        bar.advance(1);
    }
    bar.finish();
    json report = {{"model", {{"name", gen.info().name}, {"sha256", gen.info().digest}}},
                   {"data", o.data_dir.string()},
                   {"split", o.split},
                   {"frames", o.n_frames},
                   {"seeds", o.seeds},
                   {"guidance", o.guidance},
                   {"steps", o.steps},
                   {"labels", rows},
                   {"prompts", prompts}};
    return report.dump(1);
}

}  // namespace phasefusion::eval
