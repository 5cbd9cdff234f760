#include "rig/floor_path.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::rig {

double heading_of(double dx, double dz) {
    return std::atan2(dx, dz);
}

FloorPoint turn(const FloorPoint& v, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    return {v.x * c + v.z * s, -v.x * s + v.z * c};
}

namespace {

// A curve of a 10 km path is sampled no finer than this many points.
constexpr size_t kMaxSamples = 200000;

double distance(const FloorPoint& a, const FloorPoint& b) {
    return std::hypot(a.x - b.x, a.z - b.z);
}

std::vector<double> unwrapped_headings(const std::vector<FloorPoint>& p) {
    const size_t n = p.size();
    std::vector<double> h(n);
    for (size_t i = 0; i < n; ++i) {
        const FloorPoint& a = p[i == 0 ? 0 : i - 1];
        const FloorPoint& b = p[i + 1 < n ? i + 1 : n - 1];
        h[i]                = heading_of(b.x - a.x, b.z - a.z);
        if (i > 0) {
            while (h[i] - h[i - 1] > M_PI) h[i] -= 2 * M_PI;
            while (h[i] - h[i - 1] < -M_PI) h[i] += 2 * M_PI;
        }
    }
    return h;
}

}  // namespace

FloorCurve FloorCurve::from_points(std::span<const FloorPoint> points, const PathShape& shape) {
    PF_EXPECT_INPUT(points.size() >= 2, (Where{"", 0, "points"}),
                    "a path needs at least 2 points [x, z], got {}", points.size());
    std::vector<double> poly_arc(points.size(), 0.0);
    for (size_t i = 1; i < points.size(); ++i) {
        const double d = distance(points[i - 1], points[i]);
        PF_EXPECT_INPUT(std::isfinite(d) && d > 1e-6, (Where{"", 0, fmt::format("points[{}]", i)}),
                        "repeats points[{}]; consecutive points must differ", i - 1);
        poly_arc[i] = poly_arc[i - 1] + d;
    }
    const double total = poly_arc.back();
    const size_t n =
        std::clamp<size_t>(static_cast<size_t>(std::ceil(total / shape.spacing_m)), 1, kMaxSamples);
    const double h = total / static_cast<double>(n);

    // Uniform samples along the polyline, [n + 1].
    std::vector<FloorPoint> uniform(n + 1);
    size_t seg = 0;
    for (size_t k = 0; k <= n; ++k) {
        const double s = std::min(total, static_cast<double>(k) * h);
        while (seg + 2 < points.size() && poly_arc[seg + 1] < s) ++seg;
        const double w = (s - poly_arc[seg]) / (poly_arc[seg + 1] - poly_arc[seg]);
        uniform[k]     = {points[seg].x + w * (points[seg + 1].x - points[seg].x),
                          points[seg].z + w * (points[seg + 1].z - points[seg].z)};
    }
    // Reflected through the end points (odd extension): straight ends stay straight and the ends
    // stay put under the smoothing.
    const long N  = static_cast<long>(n);
    const int pad = std::max(1, static_cast<int>(std::ceil(3 * shape.corner_sigma_m / h)));
    auto sample   = [&](long k) -> FloorPoint {
        if (k < 0)
            return {2 * uniform[0].x - uniform[std::min(N, -k)].x,
                    2 * uniform[0].z - uniform[std::min(N, -k)].z};
        if (k > N)
            return {2 * uniform[N].x - uniform[std::max(0L, 2 * N - k)].x,
                    2 * uniform[N].z - uniform[std::max(0L, 2 * N - k)].z};
        return uniform[k];
    };
    FloorCurve c;
    c.p_.resize(n + 1);
    for (long k = 0; k <= N; ++k) {
        // Narrower towards the ends, so that the path ends along its own last direction (an average
        // of the directions within sigma of the end would bend an arrival's heading by degrees).
        const double to_end = static_cast<double>(std::min(k, N - k)) * h;
        const double sigma  = std::max(h, std::min(shape.corner_sigma_m, to_end / 3));
        FloorPoint acc;
        double sum = 0;
        for (int d = -pad; d <= pad; ++d) {
            const double x = d * h / sigma, w = std::exp(-0.5 * x * x);
            const FloorPoint q = sample(k + d);
            acc.x += w * q.x;
            acc.z += w * q.z;
            sum += w;
        }
        c.p_[k] = {acc.x / sum, acc.z / sum};
    }
    c.p_.front() = uniform.front();
    c.p_.back()  = uniform.back();
    c.arc_.assign(n + 1, 0.0);
    for (size_t k = 1; k <= n; ++k) c.arc_[k] = c.arc_[k - 1] + distance(c.p_[k - 1], c.p_[k]);
    c.heading_ = unwrapped_headings(c.p_);
    c.vertex_arc_.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
        const double idx = std::min(static_cast<double>(n), poly_arc[i] / h);
        const size_t i0  = std::min(n - 1, static_cast<size_t>(idx));
        c.vertex_arc_[i] = c.arc_[i0] + (idx - static_cast<double>(i0)) * (c.arc_[i0 + 1] - c.arc_[i0]);
    }
    return c;
}

double FloorCurve::sample_index(double u, size_t& i0) const {
    u              = std::clamp(u, 0.0, length());
    const auto it  = std::upper_bound(arc_.begin(), arc_.end(), u);
    i0             = std::min(arc_.size() - 2, static_cast<size_t>(std::max<long>(0, it - arc_.begin() - 1)));
    const double d = arc_[i0 + 1] - arc_[i0];
    return d > 0 ? std::clamp((u - arc_[i0]) / d, 0.0, 1.0) : 0.0;
}

FloorPoint FloorCurve::at(double u) const {
    size_t i       = 0;
    const double w = sample_index(u, i);
    return {p_[i].x + w * (p_[i + 1].x - p_[i].x), p_[i].z + w * (p_[i + 1].z - p_[i].z)};
}

double FloorCurve::heading_at(double u) const {
    size_t i       = 0;
    const double w = sample_index(u, i);
    return heading_[i] + w * (heading_[i + 1] - heading_[i]);
}

double FloorCurve::vertex_arc(size_t i) const {
    return vertex_arc_.at(i);
}

double distance_to_polyline(const FloorPoint& p, std::span<const FloorPoint> points) {
    double best = points.empty() ? 0 : distance(p, points.front());
    for (size_t i = 1; i < points.size(); ++i) {
        const FloorPoint& a = points[i - 1];
        const FloorPoint& b = points[i];
        const double dx = b.x - a.x, dz = b.z - a.z, len2 = dx * dx + dz * dz;
        const double w = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.z - a.z) * dz) / len2, 0.0, 1.0) : 0.0;
        best           = std::min(best, distance(p, {a.x + w * dx, a.z + w * dz}));
    }
    return best;
}

std::vector<FloorPoint> arrival_points(const FloorPoint& start, const FloorPoint& target,
                                       std::optional<double> heading) {
    const double chord = distance(start, target);
    PF_EXPECT_INPUT(chord > 0.05, (Where{"", 0, "arrive"}),
                    "the spot is {:.3f} m from where the take starts; give one at least 0.05 m away", chord);
    const double dx = (target.x - start.x) / chord, dz = (target.z - start.z) / chord;
    const double ex = heading ? std::sin(*heading) : dx, ez = heading ? std::cos(*heading) : dz;
    const double r = chord / 3;
    const FloorPoint c1{start.x + r * dx, start.z + r * dz}, c2{target.x - r * ex, target.z - r * ez};
    const int n = std::max(8, static_cast<int>(std::ceil(chord / 0.05)));
    std::vector<FloorPoint> out;
    for (int k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) / n, s = 1 - t;
        const double a = s * s * s, b = 3 * s * s * t, c = 3 * s * t * t, d = t * t * t;
        out.push_back({a * start.x + b * c1.x + c * c2.x + d * target.x,
                       a * start.z + b * c1.z + c * c2.z + d * target.z});
    }
    return out;
}

}  // namespace phasefusion::rig
