#include "eval/join_metrics.h"

#include <numeric>

#include "core/error.h"
#include "eval/motion_smoothness.h"

namespace phasefusion::eval {

namespace {
constexpr double kMm = 1000.0;
}

double mean_of(const std::vector<double>& v) {
    return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

void JoinSet::add(const motion::JointPositions& joints, int join) {
    jerk_curves.push_back(jerk_curve(joints, join - window / 2, window - 3));
    const double step = join_step(joints, join), med = median_frame_step(joints);
    step_mm.push_back(step * kMm);
    step_ratio.push_back(med > 0 ? step / med : 0);
}

nlohmann::json summarize_joins(const JoinSet& s, double gt_level) {
    PF_EXPECT_INPUT(s.size() > 0, (Where{"", 0, "joins"}), "no joins to summarise");
    const auto js = summarize_jerk_curves(s.jerk_curves, gt_level);
    return {{"joins", s.size()},
            {"join_step_mm", mean_of(s.step_mm)},
            {"join_step_over_median_step", mean_of(s.step_ratio)},
            {"peak_jerk", js.peak_jerk},
            {"area_under_jerk", js.area_under_jerk},
            {"mean_jerk_curve", js.mean_curve}};
}

RealJoins real_joins(const std::vector<motion::JointPositions>& clips, int window) {
    RealJoins r{JoinSet(window), 0};
    std::vector<double> all;
    for (const auto& j : clips) {
        if (j.n_frames < window + 4) continue;
        const auto jerk = max_joint_jerk(j);
        all.insert(all.end(), jerk.begin(), jerk.end());
        r.joins.add(j, j.n_frames / 2);
    }
    r.jerk_level = mean_of(all);
    return r;
}

}  // namespace phasefusion::eval
