#pragma once

#include <vector>

#include "motion/joint_positions.h"
#include "rig/foot_contacts.h"

namespace phasefusion::rig {

// Contact-driven foot locking on the SMPL-22 skeleton (docs/cleanup.md), in four stages:
//  1. the floor: where the feet touch, the contact joints' heights over the heights they have on
//     real motion give the motion's floor, smoothed over time; the whole body is moved onto y = 0;
//     a contact whose joint is then well above its contact height is dropped;
//  2. pins: the ankle and the toe are each pinned at one point while its own channel touches; the
//     first pin of a contact sits at the joint's mean position over its frames at the real contact
//     height, one that starts while the other joint is pinned one foot length from it (flat foot);
//  3. each joint's displacement onto its pins, eased from pin to pin (smoothstep, so
//     position and velocity stay continuous: no pop); ankle and toe kept one foot length apart
//     (a heel lifting rolls over the pinned toe), ankles and toes kept above the floor;
//  4. legs by two-bone IK keeping the knee's plane, the pelvis lowered (smoothly) where a leg cannot
//     reach its pin; the feet's targets stay put in the world meanwhile (a swinging foot keeps its
//     path and bends its knee more instead of dragging on the floor).
// Every bone keeps its length: the input must be rigid (motion::rigid_joints) and so is the output.
struct FootLocking {
    // Heights of the contact joints above the floor while they touch, metres: the medians over the
    // contacts of the imported Bandai dataset-2 (docs/cleanup.md).
    double toe_contact_height   = 0.005;
    double ankle_contact_height = 0.096;
    // Nothing goes below these (metres): the lowest heights of those joints in the same data.
    double toe_floor   = 0.0;
    double ankle_floor = 0.08;
    // A channel is believed only while its joint is within this of its contact height (metres, after
    // the floor is removed): the real contacts' heights spread 1-2 cm (docs/cleanup.md).
    double contact_tolerance = 0.03;
    // A pin holds while its joint (in the reference motion) stays within this of where the pin
    // began, metres across the floor; a contact that slides further is let go for the rest of it
    // (real contacts slide 2-4 cm; the model's channel sometimes stays on while the foot walks on).
    double max_pin_travel = 0.3;
    double floor_sigma_s  = 1.0;  // smoothing of the floor over time (a Gaussian's sigma, seconds)
    // Where no channel has touched for this long on either side (seconds), the lowest toe within
    // `footfall_s` of a frame is taken for a footfall and samples the floor: runs whose channels
    // stay under `on` float otherwise ("a person runs", seed 3: lowest foot 0.14 m).
    double silent_contacts_s = 0.5;
    double footfall_s        = 0.25;
    // A foot between two pins moves from the one offset to the other over the whole stretch (most
    // of it mid-swing, where the foot is high) when the stretch is at most twice this long, else
    // it eases out of and into its pins over this long (seconds). A short easing made the foot
    // catch up near the floor: GMD's skating ratio of a walk 0.48 against 0.44 (docs/cleanup.md).
    double swing_s = 0.4;
    double blend_s = 0.15;  // easing of the pelvis's lowering (seconds)
    // A leg is asked to reach at most this fraction of its length, so the knee never snaps straight.
    double max_reach = 0.995;
    // Two-bone IK's soft reach (rig/two_bone_ik.h, metres): a leg near full extension reaching for
    // a wavering target trembled at the knee (mean knee jerk of a walk 0.020 -> 0.066 with a hard
    // reach). The pelvis comes down so that pins stay inside the hard part.
    double ik_softness = 0.02;
    // How much the knee's bending plane leans towards the pelvis's facing (rig/two_bone_ik.h,
    // metres): a nearly straight leg's plane is otherwise millimetres of noise and the knee swivels.
    double knee_bend_weight = 0.06;
    // The pelvis comes down at most this far (metres); a pin further away than that allows is
    // reached for with a straight leg (a crouch looks worse than a foot that gives a little).
    double max_pelvis_drop = 0.06;
    // The feet follow the reference's offset from the rigid fit smoothed over this (a Gaussian's
    // sigma, seconds): its fast part is the recovered bones' length noise.
    double reference_smoothing_s = 0.1;
    // Offsets up to this are followed in full, fading to none at twice it (metres).
    double max_reference_offset = 0.05;
    // false: pins hold heights only (an in-place loop's feet slide with the treadmill they stand on).
    bool lock_horizontal = true;
};

struct LockedFeet {
    motion::JointPositions joints;    // [T, 22, 3], the same bone lengths as the input
    std::vector<double> floor;        // [T] the floor height that was removed
    std::vector<double> pelvis_drop;  // [T] how far the body was lowered for a leg to reach
    FootContacts contacts;            // the contacts that were pinned (implausible ones dropped)
};

// `reference` (optional, the same frames): where the feet go when free and whose contacts are
// pinned, e.g. the recovered joints `rigid` was fitted to (a rigid fit moves the feet by as much as
// the bones it averages differ); the rigid legs reach for it. Default: `rigid` itself.
LockedFeet lock_feet(const motion::JointPositions& rigid, const FootContacts& contacts, double fps,
                     const FootLocking& options = {}, const motion::JointPositions* reference = nullptr);

}  // namespace phasefusion::rig
