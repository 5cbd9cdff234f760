#pragma once

#include <optional>
#include <span>
#include <vector>

namespace phasefusion::rig {

// A point on the floor, metres (HumanML3D's axes: Y up, the floor is x and z).
struct FloorPoint {
    double x = 0, z = 0;
};

// Headings on the floor are angles about Y, atan2(dx, dz): 0 faces +Z, pi/2 faces +X, and turning a
// vector about Y by theta (x' = x cos + z sin, z' = -x sin + z cos) adds theta (motion/facing.h).
double heading_of(double dx, double dz);
FloorPoint turn(const FloorPoint& v, double theta);

// How a polyline becomes the curve a figure follows (docs/control.md): sampled every
// `spacing_m` and smoothed over arc length by a Gaussian of `corner_sigma_m`, with the ends
// reflected through the end points so that the first and last points and the first and last
// directions stay where they are. A corner then becomes a turn about a quarter of a metre wide
// (a person turns, not a skate) and stays within 0.1 m of the polyline's corner.
struct PathShape {
    double corner_sigma_m = 0.25;
    double spacing_m      = 0.02;
};

// The smoothed path, addressed by arc length u in [0, length()].
class FloorCurve {
  public:
    // At least 2 points; consecutive points must differ (BadInput otherwise, naming points[i]).
    static FloorCurve from_points(std::span<const FloorPoint> points, const PathShape& shape = {});

    double length() const { return arc_.back(); }
    FloorPoint at(double u) const;      // clamped to the ends
    double heading_at(double u) const;  // unwrapped along the curve
    double vertex_arc(size_t i) const;  // where the i-th given point lies on the curve
    size_t n_vertices() const { return vertex_arc_.size(); }

  private:
    std::vector<FloorPoint> p_;
    std::vector<double> arc_, heading_, vertex_arc_;
    double sample_index(double u, size_t& i0) const;
};

// Distance from `p` to the polyline through `points` (its segments, not the smoothed curve).
double distance_to_polyline(const FloorPoint& p, std::span<const FloorPoint> points);

// The points of a path from `start` to `target` that `generate --arrive` follows: a cubic Bezier
// leaving along the straight line to the target and arriving along `heading` (radians), or along
// the same straight line when no heading is given.
std::vector<FloorPoint> arrival_points(const FloorPoint& start, const FloorPoint& target,
                                       std::optional<double> heading);

}  // namespace phasefusion::rig
