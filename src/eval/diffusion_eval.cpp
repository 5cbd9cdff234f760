#include "eval/diffusion_eval.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/runtime.h"
#include "data/dataset_dir.h"
#include "eval/nearest_clip.h"
#include "io/motion_npy.h"
#include "model/motion_generator.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"

namespace phasefusion::eval {
using diffusion::SamplerKind;
using model::MotionGenerator;
using model::MotionRequest;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Clip {
    std::string id, label;
    std::vector<float> ric;
    int n_frames = 0;
};

struct Scores {
    double same_mm = 0, other_mm = 0, top1 = 0;
    int n = 0;
};

// Per query: nearest same-label and other-label clip distances (skipping clip `skip`).
struct QueryResult {
    double same_mm = 0, other_mm = 0;
    std::string nearest;
    bool top1 = false;
};

QueryResult query(const std::vector<float>& g, int Tg, const std::string& label,
                  const std::vector<Clip>& clips, int n_joints, int window, int skip) {
    QueryResult q;
    double same = std::numeric_limits<double>::infinity(), other = same, best = same;
    for (size_t i = 0; i < clips.size(); ++i) {
        if (static_cast<int>(i) == skip) continue;
        double d = aligned_distance(g, Tg, clips[i].ric, clips[i].n_frames, n_joints, window);
        if (clips[i].label == label)
            same = std::min(same, d);
        else
            other = std::min(other, d);
        if (d < best) {
            best      = d;
            q.nearest = clips[i].id;
            q.top1    = clips[i].label == label;
        }
    }
    q.same_mm  = 1000 * same;
    q.other_mm = 1000 * other;
    return q;
}

json scores_json(const std::vector<QueryResult>& rs) {
    double same = 0, other = 0, top1 = 0;
    int n_same = 0;
    for (const auto& r : rs) {
        if (std::isfinite(r.same_mm)) {
            same += r.same_mm;
            ++n_same;
        }
        other += r.other_mm;
        top1 += r.top1;
    }
    const double n = static_cast<double>(rs.size());
    return {{"same_mm", n_same ? same / n_same : 0.0},
            {"other_mm", other / n},
            {"top1", top1 / n},
            {"n", rs.size()}};
}

}  // namespace

std::string evaluate_diffusion(const DiffusionEvalOptions& o) {
    torch::set_num_threads(o.threads > 0 ? o.threads : runtime_threads());
    auto gen = MotionGenerator::load(o.model_dir);
    data::DatasetDir dir(o.data_dir);
    const int D = gen.model().pose_dim;
    motion::HmlLayout layout((D - 8) / 12 + 1);
    PF_EXPECT_INPUT(layout.dim == D, (Where{o.model_dir.string(), 0, "pose_dim"}), "not a HumanML3D layout");
    const int J = layout.ric.size / 3;

    std::vector<Clip> clips;
    std::vector<std::string> labels;  // in first-seen order
    std::map<std::string, int> first_clip;
    for (const auto& id : dir.split_ids(o.split)) {
        if (!fs::exists(dir.texts_path(id))) continue;
        auto caps = dir.read_captions(id);
        if (caps.empty()) continue;
        Clip c;
        c.id       = id;
        c.label    = caps.front().text;
        auto f     = dir.read_features(id);
        c.n_frames = f.n_frames;
        c.ric      = ric_rows(f, layout);
        if (!first_clip.count(c.label)) {
            first_clip[c.label] = static_cast<int>(clips.size());
            labels.push_back(c.label);
        }
        clips.push_back(std::move(c));
    }
    PF_EXPECT_INPUT(!labels.empty(), (Where{o.data_dir.string(), 0, o.split}),
                    "no captioned clip in this split");
    if (o.max_labels > 0 && static_cast<int>(labels.size()) > o.max_labels) labels.resize(o.max_labels);
    log::info("eval-diffusion", "{} labels, {} clips in the {} split", labels.size(), clips.size(), o.split);

    json report = {{"model", o.model_dir.string()},
                   {"data", o.data_dir.string()},
                   {"split", o.split},
                   {"n_labels", labels.size()},
                   {"n_clips", clips.size()},
                   {"sampler", o.ddpm ? "ddpm" : "ddim"},
                   {"steps", o.ddpm ? gen.model().config.diffusion_steps : o.steps},
                   {"frames", o.n_frames},
                   {"window", o.window},
                   {"seed", o.seed},
                   {"samples_per_label", std::max(1, o.samples_per_label)}};
    {
        std::vector<QueryResult> real;
        for (const auto& l : labels) {
            const Clip& c = clips[first_clip[l]];
            real.push_back(query(c.ric, c.n_frames, l, clips, J, o.window, first_clip[l]));
        }
        report["real_reference"] = scores_json(real);
    }
    std::vector<double> scales = o.guidance;
    if (!o.samples_dir.empty() && std::find(scales.begin(), scales.end(), o.write_guidance) == scales.end())
        scales.push_back(o.write_guidance);
    // The labels whose samples are written: spread evenly, so they show different actions.
    std::vector<int> write_index(labels.size(), -1);
    if (!o.samples_dir.empty() && o.n_write > 0) {
        const int n_write = std::min<int>(o.n_write, static_cast<int>(labels.size()));
        for (int w = 0; w < n_write; ++w) write_index[static_cast<size_t>(w) * labels.size() / n_write] = w;
    }
    json sweep = json::array();
    for (double s : scales) {
        std::vector<QueryResult> results;
        json per_label = json::array();
        for (int k = 0; k < std::max(1, o.samples_per_label); ++k) {
            MotionRequest r;
            r.captions               = labels;
            r.n_frames               = o.n_frames;
            r.sampler.kind           = o.ddpm ? SamplerKind::DDPM : SamplerKind::DDIM;
            r.sampler.steps          = o.steps;
            r.sampler.seed           = o.seed + static_cast<uint64_t>(k);
            r.sampler.guidance.scale = s;
            auto motions             = gen.generate(r);
            for (size_t i = 0; i < labels.size(); ++i) {
                auto g = ric_rows(motions[i], layout);
                results.push_back(query(g, motions[i].n_frames, labels[i], clips, J, o.window, -1));
                if (k > 0) continue;
                per_label.push_back({{"label", labels[i]},
                                     {"same_mm", results.back().same_mm},
                                     {"other_mm", results.back().other_mm},
                                     {"nearest", results.back().nearest},
                                     {"top1", results.back().top1}});
                if (s == o.write_guidance && write_index[i] >= 0) {
                    fs::create_directories(o.samples_dir);
                    const std::string stem = fmt::format("sample_{:02d}", write_index[i]);
                    io::write_features_npy(o.samples_dir / (stem + "_features.npy"), motions[i]);
                    io::write_joints_npy(o.samples_dir / (stem + "_joints.npy"),
                                         motion::recover_from_ric(motions[i], layout.n_joints));
                    per_label.back()["features"] = (o.samples_dir / (stem + "_features.npy")).string();
                    per_label.back()["joints"]   = (o.samples_dir / (stem + "_joints.npy")).string();
                }
            }
        }
        json entry        = scores_json(results);
        entry["guidance"] = s;
        if (s == o.write_guidance || scales.size() == 1) entry["per_label"] = per_label;
        sweep.push_back(entry);
        log::info("eval-diffusion", "guidance {}: same {:.1f} mm, other {:.1f} mm, top-1 {:.3f}", s,
                  entry["same_mm"].get<double>(), entry["other_mm"].get<double>(),
                  entry["top1"].get<double>());
    }
    report["sweep"] = sweep;
    return report.dump(1);
}

}  // namespace phasefusion::eval
