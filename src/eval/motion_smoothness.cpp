#include "eval/motion_smoothness.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace phasefusion::eval {
namespace {

using motion::JointPositions;
using motion::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_joints(const JointPositions& joints, int min_frames, const char* field) {
    PF_EXPECT_INPUT(joints.n_joints >= 1, (Where{"", 0, field}), "need at least 1 joint, got {}",
                    joints.n_joints);
    PF_EXPECT_INPUT(joints.n_frames >= min_frames, (Where{"", 0, field}), "need at least {} frames, got {}",
                    min_frames, joints.n_frames);
    PF_EXPECT_INPUT(joints.xyz.size() == static_cast<size_t>(joints.n_frames) * joints.n_joints * 3,
                    (Where{"", 0, field}), "holds {} values, expected [{}, {}, 3]", joints.xyz.size(),
                    joints.n_frames, joints.n_joints);
}

void check_join(const JointPositions& joints, int join) {
    PF_EXPECT_INPUT(join >= 1 && join <= joints.n_frames - 1, (Where{"", 0, "join"}),
                    "join frame {} must lie in [1, {}] (the first frame of the new segment)", join,
                    joints.n_frames - 1);
}

double horizontal_distance(const Vec3& a, const Vec3& b) {
    return std::hypot(a.x - b.x, a.z - b.z);
}

double mean_step(const JointPositions& joints, int t) {
    double sum = 0;
    for (int j = 0; j < joints.n_joints; ++j) sum += motion::norm(joints.at(t, j) - joints.at(t - 1, j));
    return sum / joints.n_joints;
}

// Nested differences in FlowMDM's order rather than x3 - 3 x2 + 3 x1 - x0, so the rounding is theirs.
double jerk_at(const JointPositions& joints, int i) {
    double peak = 0;
    for (int j = 0; j < joints.n_joints; ++j) {
        const Vec3 v0   = joints.at(i + 1, j) - joints.at(i, j);
        const Vec3 v1   = joints.at(i + 2, j) - joints.at(i + 1, j);
        const Vec3 v2   = joints.at(i + 3, j) - joints.at(i + 2, j);
        const Vec3 jerk = (v2 - v1) - (v1 - v0);
        peak            = std::max(peak, std::abs(jerk.x) + std::abs(jerk.y) + std::abs(jerk.z));
    }
    return peak;
}

}  // namespace

std::vector<double> max_joint_jerk(const JointPositions& joints) {
    check_joints(joints, 4, "joints");
    std::vector<double> out(static_cast<size_t>(joints.n_frames - 3));  // [T-3]
    for (int i = 0; i < joints.n_frames - 3; ++i) out[i] = jerk_at(joints, i);
    return out;
}

std::vector<double> jerk_curve(const JointPositions& joints, int first, int n) {
    check_joints(joints, 4, "joints");
    PF_EXPECT_INPUT(n >= 1, (Where{"", 0, "window"}), "must be at least 1 jerk frame, got {}", n);
    std::vector<double> out(static_cast<size_t>(n), kNaN);  // [n]
    // 64-bit so that a `first` near INT_MAX cannot overflow.
    for (long k = 0; k < n; ++k) {
        const long i = static_cast<long>(first) + k;
        if (i >= 0 && i < joints.n_frames - 3) out[k] = jerk_at(joints, static_cast<int>(i));
    }
    return out;
}

std::vector<double> jerk_window(const JointPositions& joints, int join, int window) {
    check_joints(joints, 4, "joints");
    check_join(joints, join);
    PF_EXPECT_INPUT(window >= 1, (Where{"", 0, "window"}), "must be at least 1 jerk frame, got {}", window);
    return jerk_curve(joints, join - window / 2, window);
}

JerkSummary summarize_jerk_curves(const std::vector<std::vector<double>>& curves, double gt_level) {
    PF_EXPECT_INPUT(!curves.empty(), (Where{"", 0, "joins"}), "need at least one jerk curve");
    const size_t n = curves.front().size();
    PF_EXPECT_INPUT(n >= 1, (Where{"", 0, "window"}), "jerk curves must hold at least 1 frame");
    for (const auto& c : curves)
        PF_EXPECT_INPUT(c.size() == n, (Where{"", 0, "window"}), "jerk curves differ in length: {} and {}", n,
                        c.size());

    JerkSummary s;
    s.mean_curve.assign(n, kNaN);  // [window]
    s.peak_jerk       = kNaN;
    s.area_under_jerk = kNaN;
    for (size_t k = 0; k < n; ++k) {
        double sum = 0;
        int count  = 0;
        for (const auto& c : curves) {
            if (std::isnan(c[k])) continue;
            sum += c[k];
            ++count;
        }
        if (count == 0) continue;
        const double mean = sum / count;
        s.mean_curve[k]   = mean;
        // FlowMDM takes max() and sum() over a curve without NaN; skipping NaN frames is the same on
        // full windows and lets clipped ones (a join near a clip's end) still count.
        s.peak_jerk = std::isnan(s.peak_jerk) ? mean : std::max(s.peak_jerk, mean);
        s.area_under_jerk =
            (std::isnan(s.area_under_jerk) ? 0 : s.area_under_jerk) + std::abs(mean - gt_level);
    }
    return s;
}

JerkSummary summarize_jerk(const std::vector<std::pair<const JointPositions*, int>>& joins, int window,
                           double gt_level) {
    PF_EXPECT_INPUT(!joins.empty(), (Where{"", 0, "joins"}), "need at least one join");
    std::vector<std::vector<double>> curves;
    curves.reserve(joins.size());
    for (const auto& [clip, join] : joins) {
        PF_EXPECT_INPUT(clip != nullptr, (Where{"", 0, "joins"}), "join at frame {} has no motion", join);
        curves.push_back(jerk_window(*clip, join, window));
    }
    return summarize_jerk_curves(curves, gt_level);
}

double join_step(const JointPositions& joints, int join) {
    check_joints(joints, 2, "joints");
    check_join(joints, join);
    return mean_step(joints, join);
}

double median_frame_step(const JointPositions& joints) {
    check_joints(joints, 2, "joints");
    std::vector<double> steps(static_cast<size_t>(joints.n_frames - 1));  // [T-1]
    for (int t = 1; t < joints.n_frames; ++t) steps[t - 1] = mean_step(joints, t);
    const size_t mid = steps.size() / 2;
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(mid), steps.end());
    const double upper = steps[mid];
    if (steps.size() % 2 == 1) return upper;
    const double lower = *std::max_element(steps.begin(), steps.begin() + static_cast<long>(mid));
    return 0.5 * (lower + upper);
}

double pose_distance(const JointPositions& a, int ta, const JointPositions& b, int tb) {
    check_joints(a, 1, "a");
    check_joints(b, 1, "b");
    PF_EXPECT_INPUT(a.n_joints == b.n_joints, (Where{"", 0, "b"}), "joint counts differ: {} and {}",
                    a.n_joints, b.n_joints);
    PF_EXPECT_INPUT(ta >= 0 && ta < a.n_frames, (Where{"", 0, "ta"}), "frame {} is outside [0, {})", ta,
                    a.n_frames);
    PF_EXPECT_INPUT(tb >= 0 && tb < b.n_frames, (Where{"", 0, "tb"}), "frame {} is outside [0, {})", tb,
                    b.n_frames);
    double sum = 0;
    for (int j = 0; j < a.n_joints; ++j) sum += motion::norm(a.at(ta, j) - b.at(tb, j));
    return sum / a.n_joints;
}

double loop_seam_error(const JointPositions& cycle) {
    check_joints(cycle, 2, "cycle");
    const int last   = cycle.n_frames - 1;
    const Vec3 root0 = cycle.at(0, 0), root_last = cycle.at(last, 0);
    const Vec3 drift{root_last.x - root0.x, 0, root_last.z - root0.z};
    double sum = 0;
    for (int j = 0; j < cycle.n_joints; ++j)
        sum += motion::norm(cycle.at(last, j) - (cycle.at(0, j) + drift));
    return sum / cycle.n_joints;
}

double root_speed(const JointPositions& joints, double fps) {
    check_joints(joints, 2, "joints");
    PF_EXPECT_INPUT(std::isfinite(fps) && fps > 0, (Where{"", 0, "fps"}),
                    "frame rate {} must be a positive number", fps);
    double path = 0;
    for (int t = 1; t < joints.n_frames; ++t)
        path += horizontal_distance(joints.at(t, 0), joints.at(t - 1, 0));
    return path / ((joints.n_frames - 1) / fps);
}

double foot_skating_ratio(const JointPositions& joints, const std::vector<int>& foot_joints, double height,
                          double velocity, int avg_window) {
    check_joints(joints, 2, "joints");
    PF_EXPECT_INPUT(!foot_joints.empty(), (Where{"", 0, "foot_joints"}), "need at least one foot joint");
    for (int f : foot_joints)
        PF_EXPECT_INPUT(f >= 0 && f < joints.n_joints, (Where{"", 0, "foot_joints"}),
                        "foot joint {} is outside [0, {})", f, joints.n_joints);
    PF_EXPECT_INPUT(std::isfinite(height), (Where{"", 0, "height"}), "must be finite, got {}", height);
    PF_EXPECT_INPUT(std::isfinite(velocity) && velocity >= 0, (Where{"", 0, "velocity"}),
                    "must be a finite speed >= 0 (metres per frame), got {}", velocity);
    PF_EXPECT_INPUT(avg_window >= 1, (Where{"", 0, "avg_window"}), "must be at least 1 frame pair, got {}",
                    avg_window);

    const int n_pairs = joints.n_frames - 1;
    std::vector<char> skating(static_cast<size_t>(n_pairs), 0);  // [T-1], any foot
    std::vector<double> speed(static_cast<size_t>(n_pairs));     // [T-1], one foot, m/frame
    for (int f : foot_joints) {
        for (int p = 0; p < n_pairs; ++p)
            speed[p] = horizontal_distance(joints.at(p + 1, f), joints.at(p, f));
        for (int p = 0; p < n_pairs; ++p) {
            const bool contact = joints.at(p, f).y < height && joints.at(p + 1, f).y < height;
            if (!contact || !(speed[p] > velocity)) continue;
            // uniform_filter1d(size, mode='constant', origin=0): zero padding, still divided by size.
            const int lo = p - avg_window / 2;
            double sum   = 0;
            for (int q = std::max(lo, 0); q < std::min(lo + avg_window, n_pairs); ++q) sum += speed[q];
            if (sum / avg_window > velocity) skating[p] = 1;
        }
    }
    return static_cast<double>(std::count(skating.begin(), skating.end(), 1)) / n_pairs;
}

}  // namespace phasefusion::eval
