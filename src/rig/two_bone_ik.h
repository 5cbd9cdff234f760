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
struct TwoBoneOptions {
    // > 0 (metres): the last stretch of the reach is softened: a target within `softness` of full
    // extension, or beyond, is approached along an exponential that reaches full extension only at
    // infinity, so the knee does not snap straight and back as the target's distance wavers around
    // the leg's length (the target is then missed by up to 0.37 softness at full extension).
    double softness = 0;
    // > 0 (metres): the bending plane is the old mid's offset across the root-target line plus this
    // much of `bend`: a nearly straight chain, whose offset is a few millimetres of noise, bends
    // where the hint says instead of swivelling frame to frame.
    double bend_weight = 0;
    // The mid joint is a hinge that only bends towards `bend` (a knee towards the front): an offset
    // pointing away from it is mirrored to its side, so a nearly straight leg never folds backwards.
    bool hinge = false;
};

TwoBoneSolution solve_two_bone_ik(const motion::Vec3& root, const motion::Vec3& mid, const motion::Vec3& end,
                                  const motion::Vec3& target, const motion::Vec3& bend,
                                  const TwoBoneOptions& options = {});

}  // namespace phasefusion::rig
