#pragma once

#include <cstdint>
#include <vector>

#include "motion/joint_positions.h"

namespace phasefusion::eval {

// What the clean-up stage (rig/motion_cleanup.h) is judged by, on SMPL-22 joints (metres, Y up,
// floor at y = 0). Pure; bad shapes throw Error{BadInput}.

// Mean horizontal speed (m/s) of the four contact joints (left ankle 7, left toe 10, right ankle 8,
// right toe 11) over the frame pairs where that joint's contact channel is on in both frames.
// `contacts` [T, 4] in the features' channel order; 0 when no pair is in contact.
double contact_foot_speed(const motion::JointPositions& joints, const std::vector<uint8_t>& contacts,
                          double fps);

// The largest max - min over the clip of any bone's length (metres); `parents` as the skeleton's.
double bone_length_spread(const motion::JointPositions& joints, const std::vector<int>& parents);

// The mean over frames of how far the lowest of the four foot joints is below the floor (metres;
// 0 for a frame above it): penetration.
double below_floor(const motion::JointPositions& joints);

// The median over frames of the lowest foot joint's height (metres): about 0 for a grounded motion.
double median_lowest_foot(const motion::JointPositions& joints);

}  // namespace phasefusion::eval
