// Mirroring features must be the same as extracting features from mirrored joints, so a mirrored
// clip is a real clip of the opposite-handed motion, not an approximation.
#include "motion/hml_mirror.h"

#include <gtest/gtest.h>

#include <cmath>

#include "io/motion_npy.h"
#include "motion/hml_features.h"
#include "motion/hml_layout.h"
#include "support/shared_data.h"

namespace phasefusion::motion {
namespace {

TEST(HmlMirror, JointMapSwapsTheTwinChainsAndIsAnInvolution) {
    for (const HmlSkeleton* s : {&t2m_skeleton(), &kit_skeleton()}) {
        auto map = mirror_joint_map(*s);
        for (int j = 0; j < s->n_joints(); ++j) EXPECT_EQ(map[map[j]], j) << s->name << " joint " << j;
        EXPECT_EQ(map[0], 0);
    }
    auto map = mirror_joint_map(t2m_skeleton());
    EXPECT_EQ(map[1], 2);    // hips
    EXPECT_EQ(map[10], 11);  // feet
    EXPECT_EQ(map[20], 21);  // wrists
    EXPECT_EQ(map[15], 15);  // head
}

// Bones of equal length left and right, so that uniform_skeleton keeps the mirror symmetry.
std::vector<Vec3> symmetric_offsets(const HmlSkeleton& s) {
    auto map = mirror_joint_map(s);
    std::vector<Vec3> out(s.target_offsets.size());
    for (size_t j = 0; j < out.size(); ++j) {
        Vec3 a = s.target_offsets[j], b = s.target_offsets[static_cast<size_t>(map[j])];
        out[j] = {0.5 * (a.x - b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z)};
    }
    return out;
}

TEST(HmlMirror, MirroredFeaturesAreTheFeaturesOfTheMirroredJoints) {
    const auto& sk = t2m_skeleton();
    auto offsets   = symmetric_offsets(sk);
    // The reference scales by the left leg alone (l_idx1, l_idx2): start from a clip already on
    // the symmetric skeleton, so that mirrored and unmirrored clips get the same scale.
    auto joints =
        extract_hml_features(
            io::read_joints_npy(test::shared_path("golden/hml3d/real000021_joints.npy"), sk.n_joints()), sk,
            offsets)
            .uniform;
    auto direct = extract_hml_features(mirror_joints(joints, sk), sk, offsets).features;
    auto mirror = mirror_hml_features(extract_hml_features(joints, sk, offsets).features, sk);
    ASSERT_EQ(direct.values.size(), mirror.values.size());
    const HmlLayout L(sk.n_joints());
    double worst  = 0;
    int worst_col = -1;
    for (int t = 0; t < direct.n_frames; ++t)
        for (int k = 0; k < direct.dim; ++k) {
            double e = std::abs(direct.row(t)[k] - mirror.row(t)[k]);
            if (e > worst) worst = e, worst_col = k;
        }
    EXPECT_LT(worst, 1e-4) << L.describe_column(worst_col);
}

TEST(HmlMirror, MirroringTwiceGivesTheClipBack) {
    const auto& sk = t2m_skeleton();
    auto f         = io::read_features_npy(test::shared_path("golden/hml3d/real000021_feats.npy"), 263);
    auto back      = mirror_hml_features(mirror_hml_features(f, sk), sk);
    EXPECT_EQ(back.values, f.values);
}

}  // namespace
}  // namespace phasefusion::motion
