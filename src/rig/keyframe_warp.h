#pragma once

#include <cstdint>
#include <vector>

#include "motion/joint_positions.h"
#include "motion/quaternion.h"

namespace phasefusion::rig {

// A full-body pose to be met at an output frame (generate --keyframe, docs/control.md).
struct KeyPose {
    int frame = 0;                // output frame
    motion::JointPositions pose;  // [1, 22, 3] metres, Y up, anywhere on the floor, facing anywhere
};

// The displacement map that meets key poses: around each key frame the motion is changed by the
// difference between the key and the motion at that frame, weighted by (1 - x^2)^3 over
// x = (t - frame) / window, which is 1 with zero velocity and acceleration at the key and falls to 0
// with zero velocity and acceleration at the window's ends (no kink in the joints' paths).
struct KeyframeWarp {
    double window_s = 0.75;  // each side of the key; shrunk so no window reaches another key
};

// The key pose turned about Y and moved across the floor so that its root stands where `motion`'s
// root stands at `frame` and faces where it faces; its height is its own (a crouch stays a crouch).
motion::JointPositions place_key_pose(const motion::JointPositions& key, const motion::JointPositions& motion,
                                      int frame);

// BadInput naming keyframes[i] for a frame outside the motion, two keys at one frame or a pose that
// is not [1, 22, 3].
void check_key_poses(const std::vector<KeyPose>& keys, int n_frames);

// On rigid motion (one skeleton: `rest`, motion/rigid_fit.h): each joint's local rotation and the
// root's position displaced towards the placed key's, which is fitted with the same bones, so at the
// key frame the pose is the key's to rounding when the key has those bones (the clean-up gives the
// take the first key's, rest_of_key_pose) and the skeleton stays rigid everywhere.
motion::JointPositions meet_key_poses_rigid(const motion::JointPositions& joints,
                                            const std::vector<KeyPose>& keys, double fps,
                                            const std::vector<motion::Vec3>& rest,
                                            const KeyframeWarp& options = {});
// On any joints (the raw recovery, without the clean-up): the same weights on joint positions.
motion::JointPositions meet_key_poses(const motion::JointPositions& joints, const std::vector<KeyPose>& keys,
                                      double fps, const KeyframeWarp& options = {});

// Contacts [T, 4] (rig/foot_contacts.h's order) let go where the key poses moved their joint across
// the floor faster than `max_speed` (m/s) between `before` and `after`: a foot the displacement
// slides is not planted, and the output should not say it is.
void release_moved_contacts(const motion::JointPositions& before, const motion::JointPositions& after,
                            std::vector<uint8_t>& contacts, double fps, double max_speed = 0.05);

// The bones of a key pose as rest offsets [22] (motion::RigidFit::rest), for the take's skeleton.
std::vector<motion::Vec3> rest_of_key_pose(const KeyPose& key);

}  // namespace phasefusion::rig
