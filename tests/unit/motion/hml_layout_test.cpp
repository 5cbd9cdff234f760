#include "motion/hml_layout.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::motion {
namespace {

TEST(HmlLayout, T2mSlicesMatchTheReferenceOffsets) {
    HmlLayout l(22);
    EXPECT_EQ(l.dim, 263);
    EXPECT_EQ(l.root_linear_velocity.begin, 1);
    EXPECT_EQ(l.root_y.begin, 3);
    EXPECT_EQ(l.ric.begin, 4);
    EXPECT_EQ(l.rot6d.begin, 67);
    EXPECT_EQ(l.local_velocity.begin, 193);
    EXPECT_EQ(l.foot_contact.begin, 259);
    EXPECT_EQ(l.foot_contact.end(), 263);
    EXPECT_EQ(t2m_skeleton().feature_dim(), 263);
}

TEST(HmlLayout, KitSlicesMatchTheReferenceOffsets) {
    HmlLayout l(21);
    EXPECT_EQ(l.dim, 251);
    EXPECT_EQ(l.rot6d.begin, 64);
    EXPECT_EQ(l.local_velocity.begin, 184);
    EXPECT_EQ(l.foot_contact.begin, 247);
    EXPECT_EQ(kit_skeleton().feature_dim(), 251);
}

TEST(HmlLayout, DescribeColumnNamesSliceAndIndex) {
    HmlLayout l(22);
    EXPECT_EQ(l.describe_column(0), "root_rot_velocity[0]");
    EXPECT_EQ(l.describe_column(70), "rot6d[3]");
    EXPECT_EQ(l.describe_column(262), "foot_contact[3]");
}

TEST(HmlSkeleton, ParentsPrecedeChildrenAndChainsFollowParents) {
    for (const auto* sk : {&t2m_skeleton(), &kit_skeleton()}) {
        EXPECT_EQ(sk->parents[0], -1);
        for (int j = 1; j < sk->n_joints(); ++j) EXPECT_LT(sk->parents[j], j) << sk->name;
        for (const auto& chain : sk->kinematic_chain)
            for (size_t i = 1; i < chain.size(); ++i)
                EXPECT_EQ(sk->parents[chain[i]], chain[i - 1]) << sk->name;
        EXPECT_EQ(static_cast<int>(sk->target_offsets.size()), sk->n_joints());
    }
    EXPECT_THROW(skeleton_by_name("smplx"), Error);
}

}  // namespace
}  // namespace phasefusion::motion
