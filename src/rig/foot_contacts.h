#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "motion/feature_frames.h"

namespace phasefusion::rig {

// The four foot-contact channels of HumanML3D features, in their column order.
enum ContactChannel { kLeftAnkle = 0, kLeftToe = 1, kRightAnkle = 2, kRightToe = 3 };
inline constexpr int kContactChannels = 4;
// The SMPL-22 joint each channel belongs to (left ankle, left toe, right ankle, right toe).
inline constexpr std::array<int, kContactChannels> kContactJoints = {7, 10, 8, 11};

// Per frame, which of the four foot joints touch the floor: [T, 4] of 0 or 1.
struct FootContacts {
    int n_frames = 0;
    std::vector<uint8_t> on;  // [T, 4]

    bool at(int t, int channel) const { return on[static_cast<size_t>(t) * kContactChannels + channel] != 0; }
    void set(int t, int channel, bool v) {
        on[static_cast<size_t>(t) * kContactChannels + channel] = v ? 1 : 0;
    }
    // A foot (0 left, 1 right) is planted while its ankle or its toe touches.
    bool foot_down(int t, int foot) const { return at(t, 2 * foot) || at(t, 2 * foot + 1); }
};

struct ContactCleaning {
    // Hysteresis on the model's channel (trained on 0/1 labels): a contact starts above `on` and
    // lasts until the value falls below `off`, so a value wavering near 0.5 does not chatter.
    double on  = 0.6;
    double off = 0.4;
    // Gaps shorter than this inside a contact are filled, then contacts shorter than this are
    // dropped (seconds). Both feet may be off the floor at once: nothing forces a contact.
    double shortest_gap_s     = 0.1;
    double shortest_contact_s = 0.1;
};

// The channels as the features give them, thresholded at 0.5 (what "the features say").
FootContacts contacts_from_features(const motion::FeatureFrames& features);

// The channels cleaned: hysteresis, short gaps filled, short contacts dropped, at `fps`.
FootContacts clean_contacts(const motion::FeatureFrames& features, double fps,
                            const ContactCleaning& cleaning = {});

}  // namespace phasefusion::rig
