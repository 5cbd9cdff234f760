// Mirroring features must be the same as extracting features from mirrored joints, so a mirrored
// clip is a real clip of the opposite-handed motion, not an approximation.
#include "motion/hml_mirror.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// The twins written out by hand (HumanML3D's paramUtil chains), so that the tests below do not
// take the joint map from the code they check. Joints not listed are on the spine.
std::vector<int> twins_by_hand(const HmlSkeleton& s) {
    static const std::vector<std::pair<int, int>> kT2m = {{1, 2},   {4, 5},   {7, 8},   {10, 11},
                                                          {13, 14}, {16, 17}, {18, 19}, {20, 21}};
    static const std::vector<std::pair<int, int>> kKit = {{11, 16}, {12, 17}, {13, 18}, {14, 19},
                                                          {15, 20}, {5, 8},   {6, 9},   {7, 10}};
    std::vector<int> twin(static_cast<size_t>(s.n_joints()));
    for (int j = 0; j < s.n_joints(); ++j) twin[j] = j;
    for (auto [l, r] : s.n_joints() == 22 ? kT2m : kKit) twin[l] = r, twin[r] = l;
    return twin;
}

TEST(HmlMirror, JointMapIsTheHandWrittenTwinTable) {
    for (const HmlSkeleton* s : {&t2m_skeleton(), &kit_skeleton()})
        EXPECT_EQ(mirror_joint_map(*s), twins_by_hand(*s)) << s->name;
}

// A pose where every joint has its own position, so that left and right differ everywhere.
TEST(HmlMirror, MirroredJointsSwapTwinsAndNegateX) {
    const auto& sk = t2m_skeleton();
    JointPositions j(3, sk.n_joints());
    for (int t = 0; t < 3; ++t)
        for (int k = 0; k < sk.n_joints(); ++k)
            j.set(t, k, {0.05 + 0.1 * k + t, 0.2 * k - t, -0.3 * k + 0.5 * t});
    const auto twin        = twins_by_hand(sk);
    const JointPositions m = mirror_joints(j, sk);
    ASSERT_EQ(m.n_frames, 3);
    ASSERT_EQ(m.n_joints, sk.n_joints());
    for (int t = 0; t < 3; ++t)
        for (int k = 0; k < sk.n_joints(); ++k) {
            const Vec3 want = j.at(t, twin[k]), got = m.at(t, k);
            EXPECT_EQ(got.x, -want.x) << "frame " << t << " joint " << k;
            EXPECT_EQ(got.y, want.y) << "frame " << t << " joint " << k;
            EXPECT_EQ(got.z, want.z) << "frame " << t << " joint " << k;
        }
    // Left hip (1) now holds the right hip (2), mirrored: clearly not the input.
    EXPECT_EQ(m.at(0, 1).x, -0.25);
    EXPECT_EQ(m.at(0, 1).y, 0.4);
    EXPECT_NE(m.xyz, j.xyz);
    EXPECT_EQ(mirror_joints(m, sk).xyz, j.xyz);
}

// Every slice of a real clip's features, against the contract in hml_mirror.h: yaw velocity and
// every x negate, twins trade ric / rot6d / velocity slots, local rotations become M R M, the
// left and right foot contacts swap. All of these are sign flips and copies, so exact.
void expect_mirrored_features(const FeatureFrames& f, const FeatureFrames& m, const HmlSkeleton& sk) {
    const HmlLayout L(sk.n_joints());
    const auto twin = twins_by_hand(sk);
    ASSERT_EQ(m.n_frames, f.n_frames);
    ASSERT_EQ(m.dim, f.dim);
    for (int t = 0; t < f.n_frames; ++t) {
        SCOPED_TRACE(::testing::Message() << sk.name << " frame " << t);
        const float *in = f.row(t), *out = m.row(t);
        ASSERT_EQ(out[L.root_rot_velocity.begin], -in[L.root_rot_velocity.begin]);
        ASSERT_EQ(out[L.root_linear_velocity.begin], -in[L.root_linear_velocity.begin]);
        ASSERT_EQ(out[L.root_linear_velocity.begin + 1], in[L.root_linear_velocity.begin + 1]);
        ASSERT_EQ(out[L.root_y.begin], in[L.root_y.begin]);
        for (int j = 1; j < sk.n_joints(); ++j) {
            const float* p = in + L.ric.begin + (twin[j] - 1) * 3;
            const float* q = out + L.ric.begin + (j - 1) * 3;
            ASSERT_EQ(q[0], -p[0]) << "ric joint " << j;
            ASSERT_EQ(q[1], p[1]) << "ric joint " << j;
            ASSERT_EQ(q[2], p[2]) << "ric joint " << j;
            // 6D = [R00 R10 R20 R01 R11 R21]; M R M flips the entries with exactly one x index.
            const float* r      = in + L.rot6d.begin + (twin[j] - 1) * 6;
            const float* w      = out + L.rot6d.begin + (j - 1) * 6;
            const float sign[6] = {1, -1, -1, -1, 1, 1};
            for (int c = 0; c < 6; ++c)
                ASSERT_EQ(w[c], sign[c] * r[c]) << "rot6d joint " << j << " entry " << c;
        }
        for (int j = 0; j < sk.n_joints(); ++j) {
            const float* p = in + L.local_velocity.begin + twin[j] * 3;
            const float* q = out + L.local_velocity.begin + j * 3;
            ASSERT_EQ(q[0], -p[0]) << "velocity joint " << j;
            ASSERT_EQ(q[1], p[1]) << "velocity joint " << j;
            ASSERT_EQ(q[2], p[2]) << "velocity joint " << j;
        }
        const int c = L.foot_contact.begin;
        ASSERT_EQ(out[c], in[c + 2]);
        ASSERT_EQ(out[c + 1], in[c + 3]);
        ASSERT_EQ(out[c + 2], in[c]);
        ASSERT_EQ(out[c + 3], in[c + 1]);
    }
}

TEST(HmlMirror, FeaturesOfARealClipHaveLeftAndRightSwappedAndXNegated) {
    struct Clip {
        const HmlSkeleton* sk;
        const char* file;
    };
    for (const Clip& c :
         {Clip{&t2m_skeleton(), "golden/hml3d/real000021_feats.npy"},
          Clip{&kit_skeleton(), "golden/hml3d/kit_real000021_mapped_12p5fps_yaw40_feats.npy"}}) {
        ASSERT_TRUE(test::has_shared(c.file));
        const auto f = io::read_features_npy(test::shared_path(c.file), c.sk->feature_dim());
        const auto m = mirror_hml_features(f, *c.sk);
        expect_mirrored_features(f, m, *c.sk);
        // Not the identity: the clip turns (yaw velocity) and is not left/right symmetric.
        const HmlLayout L(c.sk->n_joints());
        double max_yaw = 0, max_diff = 0;
        for (int t = 0; t < f.n_frames; ++t) {
            max_yaw = std::max(max_yaw, std::abs(static_cast<double>(f.row(t)[L.root_rot_velocity.begin])));
            for (int k = 0; k < f.dim; ++k)
                max_diff = std::max(max_diff, std::abs(static_cast<double>(m.row(t)[k]) - f.row(t)[k]));
        }
        EXPECT_GT(max_yaw, 1e-3) << c.sk->name << ": the yaw velocity negation is untested on this clip";
        EXPECT_GT(max_diff, 0.05) << c.sk->name << ": mirroring changed next to nothing";
        EXPECT_NE(m.values, f.values);
    }
}

}  // namespace
}  // namespace phasefusion::motion
