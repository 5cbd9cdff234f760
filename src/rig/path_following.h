#pragma once

#include <span>
#include <vector>

#include "motion/joint_positions.h"
#include "rig/floor_path.h"

namespace phasefusion::rig {

// Path following by warping the motion's own root path onto the requested one (docs/control.md).
// The root's travel is its xz path smoothed over about a stride; the figure keeps its stride, its
// sway about that travel and its facing relative to the direction of travel, while the travel
// itself is laid along the path: a walk forward faces the path's tangent, turns where it turns and
// reaches its end with the take's end.
struct PathFollowing {
    // The Gaussian over time (seconds) that turns the root's path into its travel: a walk's
    // side-to-side sway (a stride's period, about 1 s) is filtered to 4 % of its size.
    double travel_sigma_s = 0.4;
    // Below this travel speed (m/s) the direction of travel is held from the nearest frame that
    // moves (a figure standing has no direction of travel).
    double min_speed = 0.15;
};

// The root's travel: where the smoothed root is, how far it has gone and which way it goes.
struct RootTravel {
    std::vector<FloorPoint> centre;  // [T]
    std::vector<double> arc;         // [T] metres from frame 0
    std::vector<double> heading;     // [T] unwrapped, radians (floor_path.h)
    double length() const { return arc.empty() ? 0 : arc.back(); }
};
RootTravel measure_travel(const motion::JointPositions& joints, double fps,
                          const PathFollowing& options = {});

// `joints` [T, J, 3] at `fps` laid along `path`: frame 0 at its start, the last frame at its end.
// Without `times`, the distance along the path is the motion's own distance travelled, scaled to
// the path's length. With `times` (seconds, one per given point, times[0] = 0), the figure is at
// point i at time times[i], moving between them as its own motion moves. Heights are kept.
motion::JointPositions follow_path(const motion::JointPositions& joints, double fps, const FloorCurve& path,
                                   std::span<const double> times = {}, const PathFollowing& options = {});

}  // namespace phasefusion::rig
