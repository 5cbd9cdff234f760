#include "constructed_motion.h"

#include <cmath>

namespace phasefusion::test {

namespace {
motion::Vec3 base(int j) {
    const bool foot = j == 10 || j == 11;
    return {j / 8.0, foot ? 1.0 / 32 : 0.5 + j / 64.0, j / 16.0};
}
}  // namespace

motion::JointPositions step_clip(int T) {
    motion::JointPositions out(T, 22);
    for (int t = 0; t < T; ++t)
        for (int j = 0; j < 22; ++j) {
            const double s = t >= T / 2 ? step_s(j) : 0.0;
            const auto b   = base(j);
            out.set(t, j, {b.x + t * kStepV, b.y + s, b.z + s});
        }
    return out;
}

motion::JointPositions turning_clip(int T, double theta) {
    motion::JointPositions out(T, 22);
    for (int t = 0; t < T; ++t)
        for (int j = 0; j < 22; ++j) {
            // Relative to the pelvis (joint 0), which stands on the axis.
            const auto b = base(j), b0 = base(0);
            const double x = b.x - b0.x, z = b.z - b0.z, a = theta * t;
            out.set(
                t, j,
                {t * kStepV + x * std::cos(a) + z * std::sin(a), b.y, -x * std::sin(a) + z * std::cos(a)});
        }
    return out;
}

StepJoinExpect step_join_expect(const std::vector<int>& n_frames, int W) {
    StepJoinExpect e;
    double step = 0;
    for (int j = 0; j < 22; ++j) step += std::sqrt(kStepV * kStepV + 2 * step_s(j) * step_s(j)) / 22;
    e.join_step_mm     = 1000 * step;
    e.step_over_median = step / kStepV;
    e.median_step_mm   = 1000 * kStepV;
    // Jerk: FlowMDM's crop is jerk frames [m - W/2, m - W/2 + W - 3); the step's three frames
    // m-3, m-2, m-1 sit at W/2 - 3, W/2 - 2, W/2 - 1, the same in every clip.
    e.mean_jerk_curve.assign(static_cast<size_t>(W - 3), 0.0);
    e.mean_jerk_curve[W / 2 - 3] = 2 * kStepSMax;
    e.mean_jerk_curve[W / 2 - 2] = 4 * kStepSMax;
    e.mean_jerk_curve[W / 2 - 1] = 2 * kStepSMax;
    e.peak_jerk                  = 4 * kStepSMax;
    // The real level: each clip's jerk sums to 8 s_max over its T - 3 jerk frames.
    double jerk_frames = 0;
    for (int T : n_frames) jerk_frames += T - 3;
    e.jerk_level = 8 * kStepSMax * static_cast<double>(n_frames.size()) / jerk_frames;
    for (double c : e.mean_jerk_curve) e.area_under_jerk += std::abs(c - e.jerk_level);
    // Skating: frame pairs (p, p + 1) with both frames before m (m - 1 of the T - 1 pairs); in the
    // window's 30 frames the 14 pairs before the step of its 29. The 5-pair mean is at least 3 v / 5
    // at the ends (zero padding), above 0.025.
    for (int T : n_frames)
        e.skating_whole += static_cast<double>(T / 2 - 1) / (T - 1) / static_cast<double>(n_frames.size());
    e.skating_window = static_cast<double>(W / 2 - 1) / (W - 1);
    return e;
}

}  // namespace phasefusion::test
