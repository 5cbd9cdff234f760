#include "io/bvh_writer.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::io {
namespace {

// Reads `relative`, writes it to a temporary folder, reads it back and compares everything.
void expect_round_trip(const std::string& relative) {
    BVHFile original = read_bvh(test::shared_path(relative));
    test::TempDir dir;
    auto path = dir / "copy.bvh";
    write_bvh(path, original);
    EXPECT_EQ(test::count_entries(dir.path()), 1u) << "no temporary file may be left behind";
    BVHFile copy = read_bvh(path);

    ASSERT_EQ(copy.joints.size(), original.joints.size());
    for (size_t j = 0; j < copy.joints.size(); ++j) {
        EXPECT_EQ(copy.joints[j].name, original.joints[j].name);
        EXPECT_EQ(copy.joints[j].parent, original.joints[j].parent);
        EXPECT_EQ(copy.joints[j].end_site, original.joints[j].end_site);
        EXPECT_EQ(copy.joints[j].channels, original.joints[j].channels);
        EXPECT_NEAR(motion::norm(copy.joints[j].offset - original.joints[j].offset), 0, 1e-6);
    }
    EXPECT_EQ(copy.n_frames, original.n_frames);
    EXPECT_EQ(copy.fps(), original.fps());
    EXPECT_NEAR(copy.frame_time, original.frame_time, 1e-12);
    EXPECT_EQ(copy.position_mode, original.position_mode);

    motion::JointPositions a = bvh_positions(original, true), b = bvh_positions(copy, true);
    ASSERT_EQ(a.xyz.size(), b.xyz.size());
    double worst = 0;
    for (size_t i = 0; i < a.xyz.size(); ++i) worst = std::max(worst, std::abs(a.xyz[i] - b.xyz[i]));
    EXPECT_LT(worst, 1e-3) << relative << ": largest position change in cm";
}

TEST(BVHWriter, RoundTripsBandai) {
    expect_round_trip("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh");
}
TEST(BVHWriter, RoundTripsCmuVariantA) {
    expect_round_trip("data/cmu/bvh/007_12.bvh");
}
TEST(BVHWriter, RoundTripsCmuVariantB) {
    expect_round_trip("data/cmu/bvh/002_03.bvh");
}

BVHFile tiny() {
    BVHFile bvh;
    bvh.source = "tiny";
    BVHJoint root;
    root.name     = "Hips";
    root.offset   = {0, 1, 0};
    root.channels = {BVHChannel::Xposition, BVHChannel::Yposition, BVHChannel::Zposition,
                     BVHChannel::Zrotation};
    BVHJoint leg;
    leg.name          = "Leg";
    leg.parent        = 0;
    leg.offset        = {0.5, -1, 0};
    leg.channels      = {BVHChannel::Xrotation};
    leg.first_channel = 4;
    BVHJoint end;
    end.name       = "Leg_End";
    end.parent     = 1;
    end.end_site   = true;
    end.offset     = {0, -1, 0};
    bvh.joints     = {root, leg, end};
    bvh.n_channels = 5;
    bvh.n_frames   = 2;
    bvh.frame_time = 0.05;
    bvh.values     = {0, 0, 0, 0, -0.0000001, 1.25, 0, -2, 90, 45};
    return bvh;
}

TEST(BVHWriter, WritesTheExpectedText) {
    EXPECT_EQ(format_bvh(tiny()),
              "HIERARCHY\n"
              "ROOT Hips\n"
              "{\n"
              "\tOFFSET 0.000000 1.000000 0.000000\n"
              "\tCHANNELS 4 Xposition Yposition Zposition Zrotation\n"
              "\tJOINT Leg\n"
              "\t{\n"
              "\t\tOFFSET 0.500000 -1.000000 0.000000\n"
              "\t\tCHANNELS 1 Xrotation\n"
              "\t\tEnd Site\n"
              "\t\t{\n"
              "\t\t\tOFFSET 0.000000 -1.000000 0.000000\n"
              "\t\t}\n"
              "\t}\n"
              "}\n"
              "MOTION\n"
              "Frames: 2\n"
              "Frame Time: 0.05\n"
              "0.000000 0.000000 0.000000 0.000000 0.000000\n"
              "1.250000 0.000000 -2.000000 90.000000 45.000000\n");
    BVHWriteOptions two;
    two.decimals = 2;
    EXPECT_NE(format_bvh(tiny(), two).find("\n1.25 0.00 -2.00 90.00 45.00\n"), std::string::npos);
}

TEST(BVHWriter, KeepsPositionsWhenAutoWouldMisreadTheMode) {
    // Replace mode with channels that look like displacements: written verbatim, Auto would read
    // them as AddToOffset and lift the hips by the OFFSET. The writer must prevent that.
    BVHFile bvh          = tiny();
    bvh.position_mode    = PositionChannelMode::ReplaceOffset;
    bvh.joints[0].offset = {0, 100, 0};
    ASSERT_EQ(infer_position_mode(bvh), PositionChannelMode::AddToOffset);
    BVHFile back             = parse_bvh(format_bvh(bvh), "back");
    motion::JointPositions a = bvh_positions(bvh, true), b = bvh_positions(back, true);
    for (size_t i = 0; i < a.xyz.size(); ++i) EXPECT_NEAR(a.xyz[i], b.xyz[i], 1e-5);
}

TEST(BVHWriter, RefusesInconsistentStructs) {
    BVHFile bvh = tiny();
    bvh.values.pop_back();
    try {
        format_bvh(bvh);
        FAIL() << "expected Internal";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Internal);
    }
}

TEST(BVHWriter, FailedWriteLeavesNothing) {
    test::TempDir dir;
    EXPECT_THROW(write_bvh(dir / "missing-folder" / "x.bvh", tiny()), Error);
    EXPECT_EQ(test::count_entries(dir.path()), 0u);
    write_bvh(dir / "x.bvh", tiny());
    EXPECT_EQ(read_file(dir / "x.bvh"), format_bvh(tiny()));
}

}  // namespace
}  // namespace phasefusion::io
