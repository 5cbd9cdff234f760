#pragma once

#include <vector>

namespace phasefusion::motion {

// Facing angle of every frame of [T, 22, 3] joints (Y up), radians, unwrapped: the angle about Y of
// the hips' and shoulders' right-minus-left vector, atan2(x, z), so a rotation about Y by theta
// (x' = x cos + z sin, z' = -x sin + z cos) adds theta.
std::vector<double> facing_angles(const std::vector<double>& xyz, int n_frames, int n_joints);

}  // namespace phasefusion::motion
