#pragma once

#include "motion/quaternion.h"

namespace phasefusion::rig {

// A chain root -> mid -> end (hip, knee, ankle) after solving.
struct TwoBoneSolution {
    motion::Vec3 mid, end;
    bool reached = true;  // false: the target was beyond the chain's reach (end is the nearest point)
};

// Analytic two-bone IK: `mid` and `end` move so that `end` lies on `target`, keeping both bone
// lengths and the plane the chain bends in (root, target and the old mid: the knee keeps pointing
// where it pointed). A target out of reach leaves the chain straight towards it, one too close
// folds it as far as the lengths allow. `bend` is the direction to bend towards when the old
// chain is straight (no plane to keep).
TwoBoneSolution solve_two_bone_ik(const motion::Vec3& root, const motion::Vec3& mid, const motion::Vec3& end,
                                  const motion::Vec3& target, const motion::Vec3& bend);

}  // namespace phasefusion::rig
