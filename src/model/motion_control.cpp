#include "model/motion_control.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "motion/hml_skeleton.h"
#include "rig/path_following.h"

namespace phasefusion::model {
namespace {

int total_frames(const GenerateRequest& q) {
    long n = 0;
    for (const auto& s : q.segments) n += s.n_frames;
    return static_cast<int>(std::min<long>(n, 1L << 30));
}

// Every segment's length times `k`, so that the prompts keep their shares of the take.
void scale_lengths(GenerateRequest& q, double k) {
    for (auto& s : q.segments) s.n_frames = std::max(1, static_cast<int>(std::lround(s.n_frames * k)));
}

void check_path_seconds(double seconds, double length, double speed) {
    PF_EXPECT_INPUT(
        seconds <= kMaxPathSeconds, (Where{"", 0, "path"}),
        "the path is {:.1f} m long: at this motion's {:.2f} m/s that is {:.0f} s, over the {:.0f} s a "
        "take may last",
        length, speed, seconds, kMaxPathSeconds);
}

}  // namespace

namespace {

constexpr int kMaxUntimedPasses = 3, kMaxTimedPasses = 2;

// The followed curve is no longer than the polyline (the smoothing cuts corners); an arrival's
// Bezier is no longer than its control polygon, 7/3 of the straight line.
double path_length_bound(const GenerateRequest& q) {
    double L = 0;
    if (q.path)
        for (size_t i = 1; i < q.path->points.size(); ++i)
            L += std::hypot(q.path->points[i][0] - q.path->points[i - 1][0],
                            q.path->points[i][1] - q.path->points[i - 1][1]);
    if (q.arrive) L = 7.0 / 3.0 * std::hypot(q.arrive->x, q.arrive->z);
    return L;
}

}  // namespace

int path_take_frames_bound(const GenerateRequest& q) {
    if (!q.path && !q.arrive) return total_frames(q);
    if (q.path && !q.path->times.empty())
        return static_cast<int>(std::min(1e9, std::round(q.path->times.back() * q.fps) + 1));
    const double seconds = std::min(kMaxPathSeconds, path_length_bound(q) / kMinPathSpeed);
    return std::max(total_frames(q),
                    static_cast<int>(std::ceil(seconds * q.fps * (1 + kPathLengthTolerance))) + 1);
}

int path_passes_bound(const GenerateRequest& q) {
    if (!q.path && !q.arrive) return 1;
    return q.path && !q.path->times.empty() ? kMaxTimedPasses : kMaxUntimedPasses;
}

std::vector<rig::FloorPoint> control_path_points(const GenerateRequest& q, const rig::FloorPoint& start) {
    std::vector<rig::FloorPoint> points;
    if (q.path) {
        for (const auto& p : q.path->points) points.push_back({p[0], p[1]});
    } else if (q.arrive) {
        std::optional<double> heading;
        if (q.arrive->heading) heading = *q.arrive->heading * M_PI / 180;
        points = rig::arrival_points(start, {q.arrive->x, q.arrive->z}, heading);
    }
    return points;
}

RawTake take_along_path(const GenerateRequest& q, const TakeRunner& run) {
    GenerateRequest r = q;
    r.path.reset();
    r.arrive.reset();
    r.keyframes.clear();
    r.cleanup                   = false;
    const bool timed            = q.path && !q.path->times.empty();
    const double fps            = q.fps;
    const rig::FloorPoint start = {0, 0};  // the recovery starts every take over the origin
    const rig::FloorCurve curve = rig::FloorCurve::from_points(control_path_points(q, start));
    const double L              = curve.length();
    if (timed) scale_lengths(r, (std::round(q.path->times.back() * fps) + 1.0) / total_frames(r));

    PathReport report;
    report.length_m = L;
    RawTake take;
    for (int pass = 0;; ++pass) {
        take                 = run(r);
        const auto& joints   = take.motion.joints;
        const double travel  = rig::measure_travel(joints, fps).length();
        const double seconds = std::max(1.0, joints.n_frames - 1.0) / fps;
        report.own_travel_m  = travel;
        report.tempo         = r.tempo;
        report.passes        = pass + 1;
        if (timed) {
            // Cadence first, within its range; the stride takes what is left.
            const double wanted =
                std::clamp(travel > 1e-6 ? r.tempo * L / travel : r.tempo * (1 + kPathTempoRange),
                           q.tempo * (1 - kPathTempoRange), q.tempo * (1 + kPathTempoRange));
            const double tempo = std::clamp(wanted, compose::kTimelineMinTempo, compose::kTimelineMaxTempo);
            if (pass + 1 >= kMaxTimedPasses || std::abs(tempo / r.tempo - 1) < kPathLengthTolerance) break;
            r.tempo = tempo;
            continue;
        }
        const double speed = travel / seconds;
        PF_EXPECT_INPUT(
            speed >= kMinPathSpeed, (Where{"", 0, q.path ? "path" : "arrive"}),
            "\"{}\" hardly travels ({:.2f} m/s over {:.1f} s), so the path cannot say how long it takes: "
            "give the path \"times\", or a prompt that moves (walks, runs)",
            q.segments.front().text, speed, seconds);
        const double k = L / travel;
        if (pass + 1 >= kMaxUntimedPasses || std::abs(k - 1) < kPathLengthTolerance) break;
        check_path_seconds(seconds * k, L, speed);
        scale_lengths(r, k);
    }
    std::vector<double> times;
    if (timed) times = q.path->times;
    take.motion.joints = rig::follow_path(take.motion.joints, fps, curve, times);
    take.motion.path   = report;
    return take;
}

std::vector<rig::KeyPose> key_poses_of(const GenerateRequest& q) {
    std::vector<rig::KeyPose> keys;
    for (const auto& k : q.keyframes) {
        rig::KeyPose key;
        key.frame    = k.frame;
        key.pose     = motion::JointPositions(1, static_cast<int>(k.joints.size() / 3));
        key.pose.xyz = k.joints;
        keys.push_back(std::move(key));
    }
    return keys;
}

void meet_key_poses(GeneratedMotion& m, const GenerateRequest& q) {
    if (q.keyframes.empty()) return;
    const std::vector<rig::KeyPose> keys = key_poses_of(q);
    if (m.raw_joints.n_frames > 0) {
        const motion::JointPositions before = m.joints;
        m.joints = rig::meet_key_poses_rigid(m.joints, keys, m.fps, rig::rest_of_key_pose(keys.front()));
        if (!m.contacts.empty()) rig::release_moved_contacts(before, m.joints, m.contacts, m.fps);
        m.raw_joints = rig::meet_key_poses(m.raw_joints, keys, m.fps);
    } else {
        m.joints = rig::meet_key_poses(m.joints, keys, m.fps);
    }
}

}  // namespace phasefusion::model
