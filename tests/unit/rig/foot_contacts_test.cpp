#include "rig/foot_contacts.h"

#include <gtest/gtest.h>

#include "motion/hml_layout.h"

namespace phasefusion::rig {
namespace {

// Features of 22 joints whose contact channel `channel` follows `values`, the others 0.
motion::FeatureFrames with_channel(int channel, const std::vector<float>& values) {
    const motion::HmlLayout L(22);
    motion::FeatureFrames f(static_cast<int>(values.size()), L.dim);
    for (size_t t = 0; t < values.size(); ++t)
        f.row(static_cast<int>(t))[L.foot_contact.begin + channel] = values[t];
    return f;
}

std::vector<int> channel_of(const FootContacts& c, int channel) {
    std::vector<int> out;
    for (int t = 0; t < c.n_frames; ++t) out.push_back(c.at(t, channel) ? 1 : 0);
    return out;
}

TEST(FootContacts, FeaturesThresholdedAtOneHalf) {
    const auto c = contacts_from_features(with_channel(kRightToe, {0.1f, 0.51f, 0.49f, 0.9f}));
    EXPECT_EQ(channel_of(c, kRightToe), (std::vector<int>{0, 1, 0, 1}));
    EXPECT_EQ(channel_of(c, kLeftAnkle), (std::vector<int>{0, 0, 0, 0}));
}

TEST(FootContacts, HysteresisHoldsAContactThroughAWaver) {
    // 0.55 neither starts a contact (below 0.6) nor ends one (above 0.4).
    ContactCleaning o;
    o.shortest_gap_s = o.shortest_contact_s = 0.05;  // one frame at 20 fps: no run rules
    const auto c =
        clean_contacts(with_channel(kLeftAnkle, {0.1f, 0.55f, 0.7f, 0.45f, 0.55f, 0.3f, 0.55f, 0.1f}), 20, o);
    EXPECT_EQ(channel_of(c, kLeftAnkle), (std::vector<int>{0, 0, 1, 1, 1, 0, 0, 0}));
}

TEST(FootContacts, ShortGapsAreFilledAndShortContactsDropped) {
    ContactCleaning o;  // 0.1 s = 2 frames at 20 fps
    // A one-frame gap inside a contact, a one-frame contact between two gaps, and contacts at the
    // ends (kept whatever their length: they may go on outside the clip).
    const std::vector<float> v = {1, 0, 0, 1, 1, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const auto c               = clean_contacts(with_channel(kLeftToe, v), 20, o);
    EXPECT_EQ(channel_of(c, kLeftToe), (std::vector<int>{1, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1}));
}

TEST(FootContacts, BothFeetMayBeOffTheFloor) {
    const auto c = clean_contacts(with_channel(kLeftToe, std::vector<float>(10, 0.f)), 20);
    for (int t = 0; t < 10; ++t)
        for (int ch = 0; ch < kContactChannels; ++ch) EXPECT_FALSE(c.at(t, ch));
}

}  // namespace
}  // namespace phasefusion::rig
