#pragma once

#include <filesystem>
#include <string>

#include "motion/hml_skeleton.h"
#include "motion/joint_positions.h"

namespace phasefusion::io {

// A picture of a motion: `n_poses` frames spread evenly over the clip, drawn as stick figures from
// the side (x right, y up, metres) at their real place on the ground, so the path and the pose
// changes read left to right; left limbs blue, right limbs red, the spine black. The caption is
// written above.
struct PoseStripOptions {
    int n_poses   = 8;
    int height_px = 320;
    std::string caption;
};

// The colour a pose picture draws the bone ending at `joint_name` in: blue for a left limb, red for
// a right one, near black for the spine (t2m's L_ / R_ names, KIT's L / R before an upper-case letter).
struct LimbColour {
    double r = 0, g = 0, b = 0;
};
LimbColour limb_colour(const std::string& joint_name);

void write_pose_strip(const std::filesystem::path& png, const motion::JointPositions& joints,
                      const motion::HmlSkeleton& skeleton, const PoseStripOptions& options = {});

}  // namespace phasefusion::io
