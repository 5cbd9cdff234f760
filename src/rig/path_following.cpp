#include "rig/path_following.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::rig {
namespace {

std::vector<FloorPoint> smoothed_root(const motion::JointPositions& joints, double sigma_frames) {
    const int T = joints.n_frames;
    std::vector<FloorPoint> out(static_cast<size_t>(T));
    const int reach = std::max(1, static_cast<int>(std::ceil(3 * sigma_frames)));
    for (int t = 0; t < T; ++t) {
        // Reflected through the end frames, as the path is: the travel starts and ends at the root.
        double x = 0, z = 0, sum = 0;
        const motion::Vec3 first = joints.at(0, 0), last = joints.at(T - 1, 0);
        for (int d = -reach; d <= reach; ++d) {
            const int k    = t + d;
            const double w = std::exp(-0.5 * (d / sigma_frames) * (d / sigma_frames));
            motion::Vec3 p;
            if (k < 0)
                p = first * 2 - joints.at(std::min(T - 1, -k), 0);
            else if (k >= T)
                p = last * 2 - joints.at(std::max(0, 2 * (T - 1) - k), 0);
            else
                p = joints.at(k, 0);
            x += w * p.x, z += w * p.z, sum += w;
        }
        out[static_cast<size_t>(t)] = {x / sum, z / sum};
    }
    return out;
}

// Where the body faces, for a motion that never travels: the hips' and shoulders' facing.
double body_facing(const motion::JointPositions& j, int t) {
    // t2m: hips 2 (right) and 1 (left), shoulders 17 (right) and 16 (left); forward is up x right.
    const double rx = j.at(t, 2).x - j.at(t, 1).x + j.at(t, 17).x - j.at(t, 16).x;
    const double rz = j.at(t, 2).z - j.at(t, 1).z + j.at(t, 17).z - j.at(t, 16).z;
    return heading_of(rz, -rx);
}

}  // namespace

RootTravel measure_travel(const motion::JointPositions& joints, double fps, const PathFollowing& o) {
    PF_CHECK(joints.n_frames >= 1 && joints.n_joints >= 18, "{} frames of {} joints", joints.n_frames,
             joints.n_joints);
    const int T = joints.n_frames;
    RootTravel r;
    r.centre = smoothed_root(joints, std::max(0.5, o.travel_sigma_s * fps));
    r.arc.assign(static_cast<size_t>(T), 0.0);
    r.heading.assign(static_cast<size_t>(T), 0.0);
    std::vector<uint8_t> moving(static_cast<size_t>(T), 0);
    for (int t = 0; t < T; ++t) {
        const FloorPoint& a = r.centre[static_cast<size_t>(std::max(0, t - 1))];
        const FloorPoint& b = r.centre[static_cast<size_t>(std::min(T - 1, t + 1))];
        const double dx = b.x - a.x, dz = b.z - a.z,
                     span = std::max(1, std::min(T - 1, t + 1) - std::max(0, t - 1));
        if (t > 0)
            r.arc[t] = r.arc[t - 1] +
                       std::hypot(r.centre[t].x - r.centre[t - 1].x, r.centre[t].z - r.centre[t - 1].z);
        if (std::hypot(dx, dz) / span * fps >= o.min_speed) {
            moving[t]    = 1;
            r.heading[t] = heading_of(dx, dz);
        }
    }
    // Standing frames take the direction of the last frame that moved; those before the first
    // move, the first one's; a motion that never moves, the body's facing.
    const auto first = std::find(moving.begin(), moving.end(), uint8_t(1));
    if (first == moving.end()) {
        for (int t = 0; t < T; ++t) r.heading[t] = body_facing(joints, t);
    } else {
        const int f0 = static_cast<int>(first - moving.begin());
        for (int t = 0; t < f0; ++t) r.heading[t] = r.heading[f0];
        for (int t = f0 + 1; t < T; ++t)
            if (!moving[t]) r.heading[t] = r.heading[t - 1];
    }
    for (int t = 1; t < T; ++t) {
        while (r.heading[t] - r.heading[t - 1] > M_PI) r.heading[t] -= 2 * M_PI;
        while (r.heading[t] - r.heading[t - 1] < -M_PI) r.heading[t] += 2 * M_PI;
    }
    return r;
}

motion::JointPositions follow_path(const motion::JointPositions& joints, double fps, const FloorCurve& path,
                                   std::span<const double> times, const PathFollowing& o) {
    const int T = joints.n_frames, J = joints.n_joints;
    PF_CHECK(times.empty() || times.size() == path.n_vertices(), "{} times for {} points", times.size(),
             path.n_vertices());
    const RootTravel travel = measure_travel(joints, fps, o);
    // u[t]: the distance along the path at frame t.
    std::vector<double> u(static_cast<size_t>(T), 0.0);
    if (times.empty() || T < 2) {
        const double own = travel.length();
        for (int t = 0; t < T; ++t)
            u[t] = own > 1e-9 ? travel.arc[t] / own * path.length() : path.length() * t / std::max(1, T - 1);
    } else {
        // Between given times the figure moves as its own motion moves; a small share of clock time
        // keeps the progress increasing where the motion stands still.
        const double duration = (T - 1) / fps, mean_speed = std::max(1e-3, travel.length() / duration);
        std::vector<double> q(static_cast<size_t>(T));
        for (int t = 0; t < T; ++t) q[t] = travel.arc[t] + 0.02 * mean_speed * t / fps;
        auto progress_at = [&](double seconds) {
            const double f = std::clamp(seconds * fps, 0.0, static_cast<double>(T - 1));
            const int i0   = std::min(T - 2, static_cast<int>(f));
            return q[i0] + (f - i0) * (q[i0 + 1] - q[i0]);
        };
        size_t k = 0;
        for (int t = 0; t < T; ++t) {
            while (k + 2 < times.size() && t / fps > times[k + 1]) ++k;
            const double q0 = progress_at(times[k]), q1 = progress_at(times[k + 1]);
            const double w = q1 > q0 ? std::clamp((q[t] - q0) / (q1 - q0), 0.0, 1.0) : 1.0;
            u[t]           = path.vertex_arc(k) + w * (path.vertex_arc(k + 1) - path.vertex_arc(k));
        }
    }
    motion::JointPositions out(T, J);
    for (int t = 0; t < T; ++t) {
        const FloorPoint at = path.at(u[t]);
        const double theta  = path.heading_at(u[t]) - travel.heading[t];
        const FloorPoint& c = travel.centre[t];
        for (int j = 0; j < J; ++j) {
            const motion::Vec3 p = joints.at(t, j);
            const FloorPoint d   = turn({p.x - c.x, p.z - c.z}, theta);
            out.set(t, j, {at.x + d.x, p.y, at.z + d.z});
        }
    }
    return out;
}

}  // namespace phasefusion::rig
