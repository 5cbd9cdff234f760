#include "io/bvh_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/error.h"
#include "motion/euler.h"
#include "support/shared_data.h"

namespace phasefusion::io {
namespace {

// Two joints and an End Site; 12 channels, rotations before positions on the child.
constexpr std::string_view kSmall =
    "HIERARCHY\n"                                                                   // 1
    "ROOT Hips\n"                                                                   // 2
    "{\n"                                                                           // 3
    "  OFFSET 0 90 0\n"                                                             // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"    // 5
    "  JOINT Spine\n"                                                               // 6
    "  {\n"                                                                         // 7
    "    OFFSET 0 10 0\n"                                                           // 8
    "    CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition\n"  // 9
    "    End Site\n"                                                                // 10
    "    {\n"                                                                       // 11
    "      OFFSET 0 5 0\n"                                                          // 12
    "    }\n"                                                                       // 13
    "  }\n"                                                                         // 14
    "}\n"                                                                           // 15
    "MOTION\n"                                                                      // 16
    "Frames: 3\n"                                                                   // 17
    "Frame Time: 0.0333333\n"                                                       // 18
    "0 0 0 0 0 0 0 0 0 0 0 0\n"                                                     // 19
    "1 2 3 90 0 0 0 0 0 0 0 0\n"                                                    // 20
    "0 0 0 0 0 0 0 0 90 0 0 0\n";                                                   // 21

std::string replace_once(std::string text, std::string_view from, std::string_view to) {
    size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

// Runs `f`, which must throw BadInput at test.bvh:line with a message containing `needle`.
void expect_bad_input(const std::function<void()>& f, long line, std::string_view needle) {
    try {
        f();
        ADD_FAILURE() << "expected a BadInput error mentioning '" << needle << "'";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        EXPECT_EQ(e.where().file, "test.bvh") << e.what();
        EXPECT_EQ(e.where().line, line) << e.what();
        EXPECT_NE(e.message().find(needle), std::string::npos) << "message: " << e.message();
    }
}

void expect_parse_error(const std::string& text, long line, std::string_view needle,
                        const BVHReadOptions& options = {}) {
    expect_bad_input([&] { parse_bvh(text, "test.bvh", options); }, line, needle);
}

TEST(BVHReader, ParsesStructureAndValues) {
    BVHFile bvh = parse_bvh(kSmall, "test.bvh");
    EXPECT_EQ(bvh.source, "test.bvh");
    ASSERT_EQ(bvh.joints.size(), 3u);
    EXPECT_EQ(bvh.joints[0].name, "Hips");
    EXPECT_EQ(bvh.joints[0].parent, -1);
    EXPECT_EQ(bvh.joints[0].line, 2);
    EXPECT_EQ(bvh.joints[1].name, "Spine");
    EXPECT_EQ(bvh.joints[1].parent, 0);
    EXPECT_EQ(bvh.joints[1].first_channel, 6);
    EXPECT_EQ(bvh.joints[1].channels.front(), BVHChannel::Zrotation);
    EXPECT_EQ(bvh.joints[1].channels.back(), BVHChannel::Zposition);
    EXPECT_TRUE(bvh.joints[2].end_site);
    EXPECT_EQ(bvh.joints[2].name, "Spine_End");
    EXPECT_EQ(bvh.joints[2].parent, 1);
    EXPECT_DOUBLE_EQ(bvh.joints[2].offset.y, 5);
    EXPECT_EQ(bvh.n_channels, 12);
    EXPECT_EQ(bvh.n_frames, 3);
    EXPECT_DOUBLE_EQ(bvh.frame_time, 0.0333333);
    EXPECT_DOUBLE_EQ(bvh.fps(), 30.0);
    EXPECT_DOUBLE_EQ(bvh.value(1, 3), 90);
    EXPECT_EQ(bvh.find_joint("Spine"), 1);
    EXPECT_EQ(bvh.find_joint("Spine_End"), -1);
    EXPECT_EQ(bvh.n_real_joints(), 2);
}

TEST(BVHReader, ForwardKinematicsFollowsChannelOrderAndMode) {
    BVHFile bvh = parse_bvh(kSmall, "test.bvh");
    // Spine's position channels are 0, not its OFFSET: Auto must read them as displacements.
    EXPECT_EQ(bvh.position_mode, PositionChannelMode::AddToOffset);
    motion::JointPositions p = bvh_positions(bvh, true);
    ASSERT_EQ(p.n_joints, 3);
    EXPECT_NEAR(p.at(0, 1).y, 100, 1e-12);
    EXPECT_NEAR(p.at(0, 2).y, 105, 1e-12);
    // Frame 1: hips moved by (1, 2, 3) and turned 90 degrees about Z: the spine points along -X.
    EXPECT_NEAR(p.at(1, 0).x, 1, 1e-12);
    EXPECT_NEAR(p.at(1, 0).y, 92, 1e-12);
    EXPECT_NEAR(p.at(1, 1).x, -9, 1e-12);
    EXPECT_NEAR(p.at(1, 2).x, -14, 1e-12);
    // Frame 2: Spine Yrotation 90 (channel 8) turns about the bone itself: End Site unchanged.
    EXPECT_NEAR(p.at(2, 2).y, 105, 1e-12);
    EXPECT_EQ(bvh_positions(bvh, false).n_joints, 2);
}

TEST(BVHReader, RotationChannelsComposeInChannelOrder) {
    // Hips Zrotation 90 then Xrotation 90 (R = Rz Rx): Rx takes the Spine OFFSET (0, 10, 0) to
    // (0, 0, 10), which Rz leaves alone. The other order would give (-10, 0, 0).
    std::string text = replace_once(std::string(kSmall), "1 2 3 90 0 0", "0 0 0 90 90 0");
    BVHReadOptions add;
    add.position_mode        = PositionChannelMode::AddToOffset;
    motion::JointPositions p = bvh_positions(parse_bvh(text, "test.bvh", add));
    EXPECT_NEAR(p.at(1, 1).x, 0, 1e-12);
    EXPECT_NEAR(p.at(1, 1).y, 90, 1e-12);
    EXPECT_NEAR(p.at(1, 1).z, 10, 1e-12);
    // And it agrees with motion::euler_to_quat for the ZXY order at arbitrary angles.
    text = replace_once(std::string(kSmall), "1 2 3 90 0 0", "0 0 0 31 -47 112");
    p    = bvh_positions(parse_bvh(text, "test.bvh", add));
    motion::Vec3 expected =
        motion::Vec3{0, 90, 0} +
        motion::qrot(motion::euler_to_quat(motion::EulerOrder::ZXY, {31, -47, 112}), {0, 10, 0});
    EXPECT_LT(motion::norm(p.at(1, 1) - expected), 1e-12);
}

TEST(BVHReader, ReplaceModeTakesPositionChannelsInsteadOfOffsets) {
    BVHReadOptions options;
    options.position_mode = PositionChannelMode::ReplaceOffset;
    BVHFile bvh           = parse_bvh(kSmall, "test.bvh", options);
    EXPECT_EQ(bvh.position_mode, PositionChannelMode::ReplaceOffset);
    motion::JointPositions p = bvh_positions(bvh);
    EXPECT_NEAR(p.at(0, 0).y, 0, 1e-12);  // OFFSET 90 replaced by channel 0
    EXPECT_NEAR(p.at(0, 1).y, 0, 1e-12);  // OFFSET 10 replaced by channel 0
    // Converting to the other reading keeps every global position.
    BVHFile add              = with_position_mode(bvh, PositionChannelMode::AddToOffset);
    motion::JointPositions q = bvh_positions(add);
    for (size_t i = 0; i < p.xyz.size(); ++i) EXPECT_NEAR(p.xyz[i], q.xyz[i], 1e-12);
}

TEST(BVHReader, AutoModeHeuristics) {
    // Non-root position channels equal to their OFFSET: Bandai's absolute convention.
    std::string bandai_like =
        replace_once(std::string(kSmall), "0 0 0 0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0 0 0 10 0\n");
    EXPECT_EQ(parse_bvh(bandai_like, "test.bvh").position_mode, PositionChannelMode::ReplaceOffset);
    // Root-only positions near the root OFFSET height: absolute; near zero: displacement.
    std::string root_only = replace_once(
        std::string(kSmall), "CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition",
        "CHANNELS 3 Zrotation Xrotation Yrotation");
    root_only = replace_once(root_only, "0 0 0 0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0 0\n");
    root_only = replace_once(root_only, "1 2 3 90 0 0 0 0 0 0 0 0\n", "1 2 3 90 0 0 0 0 0\n");
    root_only = replace_once(root_only, "0 0 0 0 0 0 0 0 90 0 0 0\n", "0 0 0 0 0 0 0 0 90\n");
    EXPECT_EQ(parse_bvh(root_only, "test.bvh").position_mode, PositionChannelMode::AddToOffset);
    std::string absolute = root_only;
    for (int i = 0; i < 2; ++i) absolute = replace_once(absolute, "\n0 0 0 0 0", "\n0 88 0 0 0");
    absolute = replace_once(absolute, "\n1 2 3 90", "\n1 89 3 90");
    EXPECT_EQ(parse_bvh(absolute, "test.bvh").position_mode, PositionChannelMode::ReplaceOffset);
}

TEST(BVHReader, ToleratesCrlfTabsAndSpacing) {
    std::string messy;
    for (char c : kSmall) {
        if (c == '\n')
            messy += "  \r\n";
        else if (c == ' ')
            messy += " \t  ";
        else
            messy += c;
    }
    messy = replace_once(messy, "Frames: \t  3", "Frames:3");
    messy = replace_once(messy, "ROOT \t  Hips  \r\n{", "ROOT Hips {");
    messy += "\r\n\r\n";
    BVHFile a = parse_bvh(kSmall, "test.bvh");
    BVHFile b = parse_bvh(messy, "test.bvh");
    std::string mac(kSmall);
    std::replace(mac.begin(), mac.end(), '\n', '\r');
    EXPECT_EQ(parse_bvh(mac, "test.bvh").values, a.values);
    ASSERT_EQ(b.joints.size(), a.joints.size());
    EXPECT_EQ(b.joints[0].name, "Hips");
    EXPECT_EQ(b.values, a.values);
    EXPECT_EQ(b.frame_time, a.frame_time);
    EXPECT_EQ(bvh_positions(b).xyz, bvh_positions(a).xyz);
}

TEST(BVHReader, RealBandaiFile) {
    auto path   = test::shared_path("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh");
    BVHFile bvh = read_bvh(path);
    EXPECT_EQ(bvh.source, path.string());
    EXPECT_EQ(bvh.n_real_joints(), 22);
    EXPECT_EQ(bvh.joints.size(), 27u);  // 5 End Sites
    EXPECT_EQ(bvh.joints[0].name, "joint_Root");
    EXPECT_EQ(bvh.n_channels, 22 * 6);
    EXPECT_EQ(bvh.n_frames, 265);
    EXPECT_DOUBLE_EQ(bvh.fps(), 30);
    EXPECT_EQ(bvh.position_mode, PositionChannelMode::ReplaceOffset);

    motion::JointPositions p    = bvh_positions(bvh);
    motion::SkeletonHierarchy s = bvh_skeleton(bvh);
    const int hips = s.find("Hips"), head = s.find("Head");
    // The Hips channels carry the trajectory (first frame: 1.28272 89.8345 520.858).
    EXPECT_NEAR(p.at(0, hips).x, 1.28272, 1e-9);
    EXPECT_NEAR(p.at(0, hips).y, 89.8345, 1e-9);
    EXPECT_NEAR(p.at(0, hips).z, 520.858, 1e-9);
    EXPECT_NEAR(p.at(0, head).y, 137, 2.0);  // README: head about 138 cm standing
    // Rigid bones keep their OFFSET length in every frame.
    for (const char* name : {"LowerLeg_L", "Foot_L", "LowerArm_R", "Hand_R", "Neck"}) {
        int j = s.find(name);
        ASSERT_GE(j, 0) << name;
        for (int t = 0; t < p.n_frames; t += 13)
            EXPECT_NEAR(motion::norm(p.at(t, j) - p.at(t, s.parents[j])), motion::norm(s.offsets[j]), 1e-4)
                << name;
    }
    // In ADD mode the hip would float at ~183 cm: the Auto choice matters.
    BVHReadOptions add;
    add.position_mode = PositionChannelMode::AddToOffset;
    EXPECT_GT(bvh_positions(read_bvh(path, add)).at(0, hips).y, 170);
}

TEST(BVHReader, RealCmuVariantA) {
    BVHFile bvh = read_bvh(test::shared_path("data/cmu/bvh/007_12.bvh"));
    EXPECT_EQ(bvh.joints[0].name, "CC_Base_Hip");
    EXPECT_EQ(bvh.n_real_joints(), 100);
    EXPECT_EQ(bvh.n_channels, 6 + 99 * 3);
    EXPECT_EQ(bvh.n_frames, 132);
    EXPECT_DOUBLE_EQ(bvh.fps(), 60);
    EXPECT_EQ(bvh.position_mode, PositionChannelMode::AddToOffset);
    motion::JointPositions p    = bvh_positions(bvh);
    motion::SkeletonHierarchy s = bvh_skeleton(bvh);
    EXPECT_NEAR(p.at(0, 0).y, 105, 3.0);                       // OFFSET 105.2 + a small displacement
    EXPECT_NEAR(p.at(0, s.find("CC_Base_Head")).y, 165, 5.0);  // README: head about 165 cm
}

TEST(BVHReader, RealCmuVariantB) {
    BVHFile bvh = read_bvh(test::shared_path("data/cmu/bvh/002_03.bvh"));
    EXPECT_EQ(bvh.joints[0].name, "RL_BoneRoot");
    EXPECT_EQ(bvh.n_real_joints(), 101);
    EXPECT_EQ(bvh.n_frames, 86);
    motion::JointPositions p    = bvh_positions(bvh);
    motion::SkeletonHierarchy s = bvh_skeleton(bvh);
    const int hip               = s.find("CC_Base_Hip");
    // RL_BoneRoot's Xrotation -90 turns the Z-up body upright: the hip is at a fixed 105.2 cm.
    for (int t = 0; t < p.n_frames; t += 10) EXPECT_NEAR(p.at(t, hip).y, 105.214, 1e-3);
    EXPECT_NEAR(p.at(0, s.find("CC_Base_Head")).y, 165, 5.0);
}

TEST(BVHReader, ZeroFramesIsASkeleton) {
    std::string text =
        std::string(kSmall.substr(0, kSmall.find("Frames: 3"))) + "Frames: 0\nFrame Time: 0.01\n";
    BVHFile bvh = parse_bvh(text, "test.bvh");
    EXPECT_EQ(bvh.n_frames, 0);
    EXPECT_EQ(bvh_positions(bvh).n_frames, 0);
}

// --- broken inputs: each names the file, the line and what to do ---

TEST(BVHReaderErrors, EmptyFile) {
    expect_parse_error("", 1, "empty file");
}

TEST(BVHReaderErrors, NoJoints) {
    expect_parse_error("HIERARCHY\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n", 2, "no joints");
}

TEST(BVHReaderErrors, TruncatedInsideHierarchy) {
    std::string text(kSmall.substr(0, kSmall.find("    End Site")));
    expect_parse_error(text, 9, "the file ends inside 'Spine' (opened at line 6)");
}

TEST(BVHReaderErrors, TruncatedMotion) {
    std::string text(kSmall.substr(0, kSmall.find("0 0 0 0 0 0 0 0 90")));
    expect_parse_error(text, 20, "ends after 2 of 3 frames");
}

TEST(BVHReaderErrors, MotionLineCutShort) {
    std::string text = replace_once(std::string(kSmall), "1 2 3 90 0 0 0 0 0 0 0 0", "1 2 3 90 0 0 0 0 0 0");
    expect_parse_error(text, 20, "frame 2 of 3 has 10 values, expected 12");
}

TEST(BVHReaderErrors, MotionLineTooLong) {
    std::string text =
        replace_once(std::string(kSmall), "1 2 3 90 0 0 0 0 0 0 0 0", "1 2 3 90 0 0 0 0 0 0 0 0 7 7");
    expect_parse_error(text, 20, "frame 2 of 3 has 14 values, expected 12");
}

TEST(BVHReaderErrors, ChannelCountDoesNotMatchNames) {
    std::string text = replace_once(std::string(kSmall), "CHANNELS 6 Zrotation", "CHANNELS 5 Zrotation");
    expect_parse_error(text, 9, "CHANNELS 5 of 'Spine' lists 6 channel names");
}

TEST(BVHReaderErrors, UnknownChannel) {
    std::string text = replace_once(std::string(kSmall), "Zrotation Xrotation Yrotation Xposition",
                                    "Wrotation Xrotation Yrotation Xposition");
    expect_parse_error(text, 9, "unknown channel 'Wrotation' of 'Spine'");
}

TEST(BVHReaderErrors, DuplicateChannel) {
    std::string text = replace_once(std::string(kSmall), "Zrotation Xrotation Yrotation Xposition",
                                    "Zrotation Zrotation Yrotation Xposition");
    expect_parse_error(text, 9, "listed twice");
}

TEST(BVHReaderErrors, NanAndInfinity) {
    std::string nan = replace_once(std::string(kSmall), "1 2 3 90", "1 2 nan 90");
    expect_parse_error(nan, 20, "frame 2 of 3: 'nan' (Zposition of 'Hips') is not a finite number");
    std::string inf = replace_once(std::string(kSmall), "0 0 0 0 0 0 0 0 90", "0 0 0 0 0 0 0 -inf 90");
    expect_parse_error(inf, 21, "(Xrotation of 'Spine') is not a finite number");
    std::string offset = replace_once(std::string(kSmall), "OFFSET 0 10 0", "OFFSET 0 NaN 0");
    expect_parse_error(offset, 8, "OFFSET of 'Spine': 'NaN' is not a finite number");
}

TEST(BVHReaderErrors, BadNumbers) {
    std::string value = replace_once(std::string(kSmall), "1 2 3 90", "1 2.5.1 3 90");
    expect_parse_error(value, 20, "'2.5.1' (Yposition of 'Hips') is not a number");
    std::string huge = replace_once(std::string(kSmall), "1 2 3 90", "1 2 1e999 90");
    expect_parse_error(huge, 20, "'1e999' (Zposition of 'Hips') is not a number");
    std::string offset = replace_once(std::string(kSmall), "OFFSET 0 10 0", "OFFSET 0 1O 0");
    expect_parse_error(offset, 8, "'1O' is not a number");
    std::string count = replace_once(std::string(kSmall), "OFFSET 0 10 0", "OFFSET 0 10");
    expect_parse_error(count, 8, "OFFSET of 'Spine' has 2 values, expected 3");
}

TEST(BVHReaderErrors, MissingMotion) {
    std::string text(kSmall.substr(0, kSmall.find("MOTION")));
    expect_parse_error(text, 15, "no MOTION section");
    std::string other = replace_once(std::string(kSmall), "MOTION", "MOTOIN");
    expect_parse_error(other, 16, "expected MOTION after the HIERARCHY, found 'MOTOIN'");
}

TEST(BVHReaderErrors, MissingFramesOrFrameTime) {
    std::string no_frames = replace_once(std::string(kSmall), "Frames: 3\n", "");
    expect_parse_error(no_frames, 17, "expected 'Frames: N' after MOTION");
    std::string no_time = replace_once(std::string(kSmall), "Frame Time: 0.0333333\n", "");
    expect_parse_error(no_time, 18, "expected 'Frame Time: SECONDS' after Frames");
    std::string bad_time = replace_once(std::string(kSmall), "Frame Time: 0.0333333", "Frame Time: 0");
    expect_parse_error(bad_time, 18, "is not a positive number of seconds");
    std::string bad_count = replace_once(std::string(kSmall), "Frames: 3", "Frames: three");
    expect_parse_error(bad_count, 17, "'three' is not a frame count");
    std::string cut(kSmall.substr(0, kSmall.find("Frames")));
    expect_parse_error(cut, 16, "'Frames: N' is missing");
}

TEST(BVHReaderErrors, MoreFrameLinesThanFrames) {
    std::string text = std::string(kSmall) + "0 0 0 0 0 0 0 0 0 0 0 0\n";
    expect_parse_error(text, 22, "more frame lines than 'Frames: 3' (line 17)");
}

TEST(BVHReaderErrors, UnbalancedBraces) {
    std::string missing = replace_once(std::string(kSmall), "  }\n}\n", "  }\n");
    expect_parse_error(missing, 15, "MOTION while 'Hips' (line 2) is still open: a '}' is missing");
    std::string extra = replace_once(std::string(kSmall), "  }\n}\n", "  }\n}\n}\n");
    expect_parse_error(extra, 16, "'}' without a matching '{'");
    std::string stray =
        replace_once(std::string(kSmall), "    OFFSET 0 10 0\n", "    OFFSET 0 10 0\n    {\n");
    expect_parse_error(stray, 9, "unexpected '{' inside 'Spine'");
    std::string no_open = replace_once(std::string(kSmall), "  JOINT Spine\n  {\n", "  JOINT Spine\n");
    expect_parse_error(no_open, 7, "expected '{' after 'JOINT Spine', found 'OFFSET'");
}

TEST(BVHReaderErrors, StructuralMistakes) {
    std::string no_offset = replace_once(std::string(kSmall), "    OFFSET 0 10 0\n", "");
    expect_parse_error(no_offset, 6, "'Spine' has no OFFSET");
    std::string unnamed = replace_once(std::string(kSmall), "JOINT Spine", "JOINT");
    expect_parse_error(unnamed, 6, "JOINT without a name");
    std::string end_channels = replace_once(std::string(kSmall), "      OFFSET 0 5 0\n",
                                            "      OFFSET 0 5 0\n      CHANNELS 1 Xrotation\n");
    expect_parse_error(end_channels, 13, "an End Site cannot have CHANNELS");
    std::string second_root = std::string(kSmall.substr(0, kSmall.find("MOTION"))) + "ROOT Other\n{\n}\n" +
                              std::string(kSmall.substr(kSmall.find("MOTION")));
    expect_parse_error(second_root, 16, "a second ROOT");
    std::string garbage =
        replace_once(std::string(kSmall), "    OFFSET 0 10 0\n", "    OFFSET 0 10 0\n    BONE x\n");
    expect_parse_error(garbage, 9, "unexpected 'BONE' inside 'Spine'");
}

TEST(BVHReaderErrors, ResourceLimits) {
    BVHReadOptions few_joints;
    few_joints.limits.max_joints = 2;
    expect_parse_error(std::string(kSmall), 10, "more than 2 joints", few_joints);
    BVHReadOptions few_values;
    few_values.limits.max_values = 35;
    expect_parse_error(std::string(kSmall), 17, "3 frames of 12 channels is more than 35 values", few_values);
    BVHReadOptions shallow;
    shallow.limits.max_depth = 2;
    expect_parse_error(std::string(kSmall), 10, "joints nested more than 2 deep", shallow);
    // A Frames count far beyond the limit is refused before allocating, with the default limits.
    std::string huge = replace_once(std::string(kSmall), "Frames: 3", "Frames: 900000000000");
    expect_parse_error(huge, 17, "more than 10000000 values");
}

TEST(BVHReaderErrors, MissingFileIsAnIoError) {
    try {
        read_bvh("/nonexistent/dir/clip.bvh");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
        EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/clip.bvh"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace phasefusion::io
