#include "io/rig_map.h"

#include <gtest/gtest.h>

#include <functional>

#include "bvh_fixtures.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "motion/resample.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::io {
namespace {

using motion::Vec3;

enum Smpl {
    kPelvis    = 0,
    kLHip      = 1,
    kRHip      = 2,
    kLKnee     = 4,
    kRKnee     = 5,
    kLAnkle    = 7,
    kSpine3    = 9,
    kLFoot     = 10,
    kNeck      = 12,
    kLCollar   = 13,
    kHead      = 15,
    kLShoulder = 16,
    kLElbow    = 18,
    kRElbow    = 19,
    kLWrist    = 20
};

void expect_bad_input(const std::function<void()>& f, const std::string& file, long line,
                      std::string_view needle) {
    try {
        f();
        ADD_FAILURE() << "expected a BadInput error mentioning '" << needle << "'";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        EXPECT_EQ(e.where().file, file) << e.what();
        EXPECT_EQ(e.where().line, line) << e.what();
        EXPECT_NE(e.message().find(needle), std::string::npos) << "message: " << e.message();
    }
}

double bone(const motion::JointPositions& p, int t, int a, int b) {
    return motion::norm(p.at(t, a) - p.at(t, b));
}

// What every real clip must satisfy after mapping: metres, Y up, rigid bones, left at +X of the
// body, with a walk clip travelling along Z.
struct Expect {
    double hip_height;
    bool walks_along_z;
};

void check_mapped_clip(const std::string& relative, const std::string& rig_name, Expect expect) {
    BVHFile bvh = read_bvh(test::shared_path(relative));
    RigMap map  = select_rig_map("auto", bvh);
    EXPECT_EQ(map.name, rig_name) << relative;
    motion::JointPositions p = bvh_to_smpl(bvh, map);
    ASSERT_EQ(p.n_joints, kSmplJointCount);
    ASSERT_EQ(p.n_frames, bvh.n_frames);

    EXPECT_NEAR(p.at(0, kPelvis).y, expect.hip_height, 0.05) << relative;
    Vec3 travel = p.at(p.n_frames - 1, kPelvis) - p.at(0, kPelvis);
    if (expect.walks_along_z) {
        EXPECT_GT(std::abs(travel.z), 1.5) << relative;
        EXPECT_GT(std::abs(travel.z), 5 * std::abs(travel.x)) << relative;
    }
    Vec3 heading = motion::normalize(Vec3{travel.x, 0, travel.z});
    Vec3 left    = motion::cross({0, 1, 0}, heading);  // facing +Z, left is +X
    for (int t = 0; t < p.n_frames; ++t) {
        EXPECT_GT(p.at(t, kHead).y, p.at(t, kPelvis).y + 0.4) << relative << " frame " << t;
        // Walking forwards: the left hip is on the left of the direction of travel.
        if (expect.walks_along_z) {
            EXPECT_GT(motion::dot(p.at(t, kLHip) - p.at(t, kRHip), left), 0.05) << t;
        }
    }
    // Bones that are single rigid source bones keep their length (the CC rig's twist bones sit on
    // the bone axis, so thigh, shin and forearm are rigid there too).
    for (auto [a, b] :
         {std::pair{kLHip, kLKnee}, {kLKnee, kLAnkle}, {kLElbow, kLWrist}, {kLShoulder, kLElbow}}) {
        double first = bone(p, 0, a, b);
        EXPECT_GT(first, 0.15) << relative;
        for (int t = 1; t < p.n_frames; ++t)
            ASSERT_NEAR(bone(p, t, a, b), first, 1e-4) << relative << " t=" << t;
    }
}

TEST(RigMap, SmplJointOrder) {
    const auto& names = smpl_joint_names();
    EXPECT_EQ(names[0], "pelvis");
    EXPECT_EQ(names[3], "spine1");
    EXPECT_EQ(names[10], "L_foot");
    EXPECT_EQ(names[12], "neck");
    EXPECT_EQ(names[15], "head");
    EXPECT_EQ(names[21], "R_wrist");
    EXPECT_EQ(smpl_parents()[15], 12);
    EXPECT_EQ(smpl_parents()[13], 9);
    EXPECT_EQ(builtin_rig_names(), (std::vector<std::string>{"bandai", "cc_base", "cmu", "mixamo", "smpl"}));
}

TEST(RigMap, BandaiDataset2Walk) {
    check_mapped_clip("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh", "bandai", {0.90, true});
}

TEST(RigMap, BandaiDataset1WalkFacesPlusZ) {
    check_mapped_clip("data/bandai/dataset-1/data/dataset-1_walk_normal_001.bvh", "bandai", {0.90, true});
    BVHFile bvh = read_bvh(test::shared_path("data/bandai/dataset-1/data/dataset-1_walk_normal_001.bvh"));
    motion::JointPositions p = bvh_to_smpl(bvh, builtin_rig_map("bandai"));
    EXPECT_GT(p.at(p.n_frames - 1, kPelvis).z - p.at(0, kPelvis).z, 5.0);  // README: walk moves +Z
    EXPECT_GT(p.at(0, kLHip).x - p.at(0, kPelvis).x, 0.04);                // facing +Z, left at +X
}

TEST(RigMap, CmuVariantA) {
    check_mapped_clip("data/cmu/bvh/007_12.bvh", "cc_base", {1.05, false});
}

TEST(RigMap, CmuVariantB) {
    check_mapped_clip("data/cmu/bvh/002_03.bvh", "cc_base", {1.05, true});
    BVHFile bvh              = read_bvh(test::shared_path("data/cmu/bvh/002_03.bvh"));
    motion::JointPositions p = bvh_to_smpl(bvh, builtin_rig_map("cc_base"));
    EXPECT_GT(p.at(p.n_frames - 1, kPelvis).z - p.at(0, kPelvis).z, 2.0);  // README: travels along +Z
    EXPECT_GT(p.at(0, kLHip).x - p.at(0, kPelvis).x, 0.05);
}

TEST(RigMap, SpinePointsFollowSmplProportions) {
    BVHFile bvh = read_bvh(test::shared_path("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh"));
    motion::JointPositions p = bvh_to_smpl(bvh, builtin_rig_map("bandai"));
    for (int i = 0; i < kSmplJointCount; ++i) {
        int parent = smpl_parents()[i];
        if (parent >= 0) {
            EXPECT_GT(bone(p, 0, i, parent), 0.03) << smpl_joint_names()[i];
        }
    }
    // pelvis < spine1 < spine2 < spine3 < neck < head, going up a standing body.
    double prev = p.at(0, kPelvis).y;
    for (int i : {3, 6, 9, 12, 15}) {
        EXPECT_GT(p.at(0, i).y, prev) << smpl_joint_names()[i];
        prev = p.at(0, i).y;
    }
}

TEST(RigMap, ResamplesBandaiTo20Fps) {
    BVHFile bvh = read_bvh(test::shared_path("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh"));
    motion::JointPositions p = bvh_to_smpl(bvh, builtin_rig_map("bandai"));
    motion::JointPositions q = motion::resample_linear(p, bvh.fps(), 20);
    ASSERT_EQ(q.n_frames, 177);
    for (int j = 0; j < kSmplJointCount; ++j) {
        EXPECT_EQ(q.at(0, j).y, p.at(0, j).y);
        EXPECT_EQ(q.at(2, j).z, p.at(3, j).z);  // 20 fps frame 2 = 30 fps frame 3
    }
}

TEST(RigMap, AutoPicksMixamoWithANamespace) {
    BVHFile bvh = parse_bvh(test::fixture_bvh(test::humanoid("mixamorig:", false), 2), "mixamo.bvh");
    RigMap map  = select_rig_map("auto", bvh);
    EXPECT_EQ(map.name, "mixamo");
    motion::JointPositions p = bvh_to_smpl(bvh, map);
    EXPECT_NEAR(p.at(0, kPelvis).y, 1.0, 1e-9);
    EXPECT_NEAR(p.at(0, kLHip).x, 0.09, 1e-9);
    EXPECT_NEAR(p.at(0, kLFoot).z, 0.12, 1e-9);
    EXPECT_NEAR(p.at(0, kSpine3).y, 1.32, 1e-9);
}

TEST(RigMap, AutoPicksCgspeedCmuInItsUnits) {
    BVHFile bvh = parse_bvh(test::fixture_bvh(test::humanoid("", true), 2), "cgspeed.bvh");
    RigMap map  = select_rig_map("auto", bvh);
    EXPECT_EQ(map.name, "cmu");
    EXPECT_NEAR(map.metres_per_unit, 0.0564444, 1e-6);
    motion::JointPositions p = bvh_to_smpl(bvh, map);
    EXPECT_NEAR(p.at(0, kPelvis).y, 100 * 0.0254 / 0.45, 1e-9);
    // Neck and collars are lerps that keep them off Spine1 (where cgspeed puts Neck and LeftShoulder).
    EXPECT_GT(bone(p, 0, kNeck, kSpine3), 0.1);
    EXPECT_GT(bone(p, 0, kLCollar, kSpine3), 0.1);
    EXPECT_GT(p.at(0, kLCollar).x, 0);
}

TEST(RigMap, UnknownRig) {
    std::vector<test::FixtureJoint> joints = {{"Body", -1, {0, 1, 0}}, {"Arm", 0, {1, 0, 0}}};
    BVHFile bvh                            = parse_bvh(test::fixture_bvh(joints, 1), "odd.bvh");
    expect_bad_input([&] { select_rig_map("auto", bvh); }, "odd.bvh", 2, "pass --rig NAME or a map file");
    try {
        select_rig_map("auto", bvh);
    } catch (const Error& e) {
        EXPECT_NE(e.message().find("unknown rig"), std::string::npos);
        EXPECT_NE(e.message().find("bandai: missing Hips, UpperLeg_L"), std::string::npos) << e.message();
        EXPECT_NE(e.message().find("cc_base: missing CC_Base_Pelvis"), std::string::npos) << e.message();
        EXPECT_NE(e.message().find("mixamo: missing"), std::string::npos) << e.message();
    }
    expect_bad_input([&] { select_rig_map("nosuchrig", bvh); }, "", 0, "unknown rig 'nosuchrig'");
    // A built-in map that does not fit says which joint is missing from which file.
    expect_bad_input([&] { bvh_to_smpl(bvh, builtin_rig_map("bandai")); }, "odd.bvh", 0,
                     "pelvis needs joint 'Hips', which odd.bvh does not have");
}

// A map file equal to the built-in bandai map, for the parser tests.
std::string bandai_map_text() {
    std::string text     = "# Bandai Namco, written out\nname my_bandai\nunits cm\nup y\nforward z\n";
    const RigMap builtin = builtin_rig_map("bandai");
    for (int i = 0; i < kSmplJointCount; ++i) {
        const RigSource& s = builtin.joints[i];
        text += std::string(smpl_joint_names()[i]) +
                (s.b.empty() ? " " + s.a : " lerp " + s.a + " " + s.b + " " + fmt::format("{}", s.t)) +
                "   # comment\n";
    }
    return text;
}

TEST(RigMapFile, ParsesAndMatchesTheBuiltIn) {
    test::TempDir dir;
    phasefusion::write_file_atomic(dir / "bandai.map", bandai_map_text());
    BVHFile bvh = read_bvh(test::shared_path("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh"));
    RigMap map  = select_rig_map((dir / "bandai.map").string(), bvh);
    EXPECT_EQ(map.name, "my_bandai");
    EXPECT_EQ(map.origin, (dir / "bandai.map").string());
    EXPECT_EQ(map.joints[3].b, "Spine");
    EXPECT_EQ(map.joints[3].line, 9);
    EXPECT_EQ(bvh_to_smpl(bvh, map).xyz, bvh_to_smpl(bvh, builtin_rig_map("bandai")).xyz);
}

TEST(RigMapFile, UnitsAndAxes) {
    std::string base;
    for (int i = 0; i < kSmplJointCount; ++i) base += fmt::format("{} J{}\n", smpl_joint_names()[i], i);
    RigMap m = parse_rig_map(base + "units inch\nup z\n", "z.map");
    EXPECT_DOUBLE_EQ(m.metres_per_unit, 0.0254);
    EXPECT_EQ(m.up, AxisDirection::PosZ);
    EXPECT_EQ(m.forward, AxisDirection::NegY);  // Blender's front: facing -Y with Z up
    EXPECT_DOUBLE_EQ(parse_rig_map(base + "scale 0.5\n", "s.map").metres_per_unit, 0.5);
    EXPECT_EQ(parse_rig_map(base + "up -x\nforward +y\n", "s.map").forward, AxisDirection::PosY);

    // Z up, facing -Y: source (x, y, z) -> target (x, z, -y).
    motion::SkeletonHierarchy s;
    for (int i = 0; i < kSmplJointCount; ++i) {
        s.names.push_back(fmt::format("J{}", i));
        s.parents.push_back(i == 0 ? -1 : 0);
        s.offsets.push_back({0, 0, double(i)});
    }
    m.metres_per_unit = 1;
    ResolvedRigMap r  = resolve_rig_map(m, s, "src");
    motion::JointPositions in(1, kSmplJointCount);
    for (int i = 0; i < kSmplJointCount; ++i) in.set(0, i, {1, 2, 3.0 + i});
    motion::JointPositions out = apply_rig_map(r, in);
    EXPECT_NEAR(out.at(0, 0).x, 1, 1e-12);
    EXPECT_NEAR(out.at(0, 0).y, 3, 1e-12);
    EXPECT_NEAR(out.at(0, 0).z, -2, 1e-12);
    EXPECT_NEAR(out.at(0, 21).y, 24, 1e-12);
    EXPECT_EQ(parse_length_unit("mm"), 0.001);
    EXPECT_EQ(parse_length_unit("furlong"), std::nullopt);
}

TEST(RigMapFile, Errors) {
    std::string full = bandai_map_text();
    auto err         = [&](const std::string& text, long line, std::string_view needle) {
        expect_bad_input([&] { parse_rig_map(text, "rig.map"); }, "rig.map", line, needle);
    };
    err(full + "elbow LowerArm_L\n", 28, "unknown target joint or setting 'elbow'");
    err(full + "pelvis Hips\n", 28, "'pelvis' is mapped twice");
    err("spine1 lerp Hips Spine\n", 1, "write 'spine1 lerp JOINT_A JOINT_B T'");
    err("spine1 lerp Hips Spine 1.5\n", 1, "out of range [0, 1]");
    err("spine1 lerp Hips Spine half\n", 1, "'half' is not a finite number");
    err("pelvis Hips Extra\n", 1, "write 'pelvis JOINT' or 'pelvis lerp");
    err("units parsecs\n", 1, "unknown unit 'parsecs'");
    err("units cm\nscale 0.1\n", 2, "units/scale given twice");
    err("up w\n", 1, "'up' must be x, y, z, -x, -y or -z");
    err("pelvis Hips\n", 0, "does not say where L_hip, R_hip");
    err(full + "up z\n", 0, "up (z) and forward (z) must be different axes");

    // A source joint missing from the BVH is reported at the map line that names it.
    std::string wrong = full;
    wrong.replace(wrong.find("neck Neck"), 9, "neck Nek ");
    BVHFile bvh = read_bvh(test::shared_path("data/bandai/dataset-2/data/dataset-2_walk_normal_002.bvh"));
    RigMap map  = parse_rig_map(wrong, "rig.map");
    expect_bad_input([&] { bvh_to_smpl(bvh, map); }, "rig.map", 18, "neck needs joint 'Nek'");
    // Two SMPL joints joined by a bone on the same source point would give NaN rotations later.
    std::string same = full;
    same.replace(same.find("L_collar Shoulder_L"), 19, "L_collar Chest     ");
    expect_bad_input([&] { bvh_to_smpl(bvh, parse_rig_map(same, "rig.map")); }, "rig.map", 19,
                     "L_collar and its parent spine3 fall on the same point");
    try {
        read_rig_map("/nonexistent/rig.map");
        ADD_FAILURE() << "expected an Io error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
    }
}

}  // namespace
}  // namespace phasefusion::io
