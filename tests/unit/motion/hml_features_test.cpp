// Invariants of the feature extraction beyond the golden cases: rigid-motion invariance, exact
// recovery where the heading never wraps, and the documented reference quirks.
#include "motion/hml_features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "motion/hml_layout.h"
#include "motion/hml_recover.h"

namespace phasefusion::motion {
namespace {

// A T-pose on the target skeleton walking along +X while turning slowly (less than 180 degrees
// overall, so no heading wrap), with a swinging leg so contacts change.
JointPositions walking_clip(int T, double yaw_per_frame) {
    const auto& sk = t2m_skeleton();
    JointPositions out(T, sk.n_joints());
    for (int t = 0; t < T; ++t) {
        Quat yaw = qaxis_angle({0, 1, 0}, 0.3 + yaw_per_frame * t);
        Quat leg = qaxis_angle({1, 0, 0}, 0.4 * std::sin(0.3 * t));
        std::vector<Vec3> p(sk.n_joints());
        std::vector<Quat> g(sk.n_joints());
        p[0] = {0.02 * t, 0.95, 0.01 * t};
        g[0] = yaw;
        for (int j = 1; j < sk.n_joints(); ++j) {
            int parent = sk.parents[j];
            Quat local = (j == 4 || j == 7) ? leg : Quat{};
            g[j]       = qmul(g[parent], local);
            p[j]       = p[parent] + qrot(g[parent], sk.target_offsets[j]);
        }
        for (int j = 0; j < sk.n_joints(); ++j) out.set(t, j, p[j]);
    }
    return out;
}

TEST(HmlFeatures, InvariantToYawAndTranslationOfTheInput) {
    JointPositions a = walking_clip(60, 0.01);
    JointPositions b = a;
    Quat q           = qaxis_angle({0, 1, 0}, 1.1);
    for (int t = 0; t < b.n_frames; ++t)
        for (int j = 0; j < b.n_joints; ++j) b.set(t, j, qrot(q, a.at(t, j)) + Vec3{3.0, 0.2, -1.0});
    auto fa = extract_hml_features(a, t2m_skeleton()).features;
    auto fb = extract_hml_features(b, t2m_skeleton()).features;
    ASSERT_EQ(fa.values.size(), fb.values.size());
    for (size_t i = 0; i < fa.values.size(); ++i) EXPECT_NEAR(fa.values[i], fb.values[i], 2e-5) << i;
}

TEST(HmlFeatures, RecoverGivesGlobalPositionsWithoutHeadingWrap) {
    auto r  = extract_hml_features(walking_clip(50, 0.01), t2m_skeleton());
    auto rj = recover_from_ric(r.features, 22);
    ASSERT_EQ(rj.n_frames, 49);
    double worst = 0;
    for (int t = 0; t < rj.n_frames; ++t)
        for (int j = 0; j < 22; ++j) worst = std::max(worst, norm(rj.at(t, j) - r.global.at(t, j)));
    EXPECT_LT(worst, 1e-5);  // float32 features
}

TEST(HmlFeatures, FloorOriginAndFacing) {
    auto r       = extract_hml_features(walking_clip(40, 0.0), t2m_skeleton());
    double min_y = 1e9;
    for (size_t i = 1; i < r.global.xyz.size(); i += 3) min_y = std::min(min_y, r.global.xyz[i]);
    EXPECT_NEAR(min_y, 0.0, 1e-12);
    EXPECT_NEAR(r.global.at(0, 0).x, 0.0, 1e-12);
    EXPECT_NEAR(r.global.at(0, 0).z, 0.0, 1e-12);
    // Facing +Z at frame 0: the left hip is at +X of the right hip (HumanML3D's convention).
    EXPECT_GT(r.global.at(0, 1).x, r.global.at(0, 2).x);
    EXPECT_NEAR(r.global.at(0, 1).z, r.global.at(0, 2).z, 1e-9);
}

TEST(HmlFeatures, T2mContactsUseStrictSquaredDisplacementThreshold) {
    // A still clip: every displacement is 0 < 0.002, so every contact is 1.
    JointPositions still = walking_clip(1, 0.0);
    JointPositions clip(10, 22);
    for (int t = 0; t < 10; ++t)
        for (int j = 0; j < 22; ++j) clip.set(t, j, still.at(0, j));
    auto f = extract_hml_features(clip, t2m_skeleton()).features;
    HmlLayout l(22);
    for (int t = 0; t < f.n_frames; ++t)
        for (int k = 0; k < 4; ++k) EXPECT_EQ(f.row(t)[l.foot_contact.begin + k], 1.f);
    // Rot6d of the identity local rotation is (1, 0, 0, 0, 1, 0).
    EXPECT_FLOAT_EQ(f.row(0)[l.rot6d.begin + 0], 1.f);
    EXPECT_FLOAT_EQ(f.row(0)[l.rot6d.begin + 4], 1.f);
    EXPECT_NEAR(f.row(0)[l.rot6d.begin + 1], 0.f, 1e-7);
}

TEST(HmlFeatures, RejectsWrongJointCountAndNonFiniteInput) {
    JointPositions bad(5, 21);
    EXPECT_THROW(extract_hml_features(bad, t2m_skeleton()), Error);
    JointPositions nan = walking_clip(5, 0.0);
    nan.xyz[7]         = std::nan("");
    EXPECT_THROW(extract_hml_features(nan, t2m_skeleton()), Error);
    EXPECT_THROW(extract_hml_features(walking_clip(1, 0.0), t2m_skeleton()), Error);
}

}  // namespace
}  // namespace phasefusion::motion
