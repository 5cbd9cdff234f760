#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/bvh_reader.h"
#include "motion/joint_positions.h"
#include "motion/skeleton_hierarchy.h"

namespace phasefusion::io {

// Maps the named joints of any BVH skeleton onto HumanML3D's 22 SMPL joints, in metres, Y up, with
// the subject's left at +X when it faces +Z (HumanML3D's frame: L_hip is at +X of the pelvis).

inline constexpr int kSmplJointCount = 22;
// pelvis L_hip R_hip spine1 L_knee R_knee spine2 L_ankle R_ankle spine3 L_foot R_foot neck
// L_collar R_collar head L_shoulder R_shoulder L_elbow R_elbow L_wrist R_wrist.
const std::array<std::string_view, kSmplJointCount>& smpl_joint_names();
// HumanML3D's kinematic tree over those joints (-1 for the pelvis).
const std::array<int, kSmplJointCount>& smpl_parents();

// A signed coordinate axis of the source: +X ... -Z.
enum class AxisDirection { PosX, NegX, PosY, NegY, PosZ, NegZ };
std::string_view to_string(AxisDirection axis);  // "x", "-x", ...

// One target joint: source joint `a`, or the point lerp(a, b, t) = a + t (b - a) on the way to `b`
// (for rigs with fewer spine joints than SMPL). Names match exactly or after dropping a "prefix:"
// namespace from the file's names (mixamorig:Hips matches Hips).
struct RigSource {
    std::string a;
    std::string b;  // empty: the joint is `a` itself
    double t  = 0;
    long line = 0;  // map-file line, 0 for built-in maps
};

struct RigMap {
    std::string name;    // "bandai", or the map file's `name`
    std::string origin;  // "built-in" or the map file path
    std::array<RigSource, kSmplJointCount> joints;
    double metres_per_unit = 0.01;  // the source's length unit
    AxisDirection up       = AxisDirection::PosY;
    // The way the subject faces in the source frame (so that up x forward is its left).
    AxisDirection forward = AxisDirection::PosZ;
};

// Built-in maps, all for Y-up sources facing +Z:
//   bandai   Bandai Namco Research Motion (joint_Root/Hips/Spine/Chest...), cm
//   cc_base  CMU on Reallusion CC_Base (both variants; RL_BoneRoot's -90 degree X rotation already
//            makes the world Y up), cm
//   cmu      cgspeed / Hahne CMU conversions (Hips, LowerBack, LeftUpLeg...), in CMU's ASF unit,
//            1/0.45 inch = 0.0564 m (what those files hold)
//   mixamo   Mixamo (mixamorig:Hips, ...; any "prefix:" namespace), cm
const std::vector<std::string>& builtin_rig_names();
// Throws BadInput (field "--rig") for an unknown name, listing the built-in ones.
RigMap builtin_rig_map(std::string_view name);

// Map-file format, one statement a line, '#' starts a comment:
//   name NAME                      optional label for messages
//   units cm|m|mm|inch             or: scale METRES_PER_UNIT (e.g. 0.01)
//   up x|y|z|-x|-y|-z              default y
//   forward x|y|z|-x|-y|-z         default z (for up z: -y, Blender's front view)
//   TARGET SOURCE                  e.g. "pelvis Hips"
//   TARGET lerp SOURCE_A SOURCE_B T e.g. "spine2 lerp Spine Chest 0.5", 0 <= T <= 1
// TARGET is one of smpl_joint_names() (case-insensitive); all 22 must be given, once each.
// Errors are BadInput with Where{source, line}.
RigMap parse_rig_map(std::string_view text, const std::string& source);
RigMap read_rig_map(const std::filesystem::path& path);

// "cm" -> 0.01 etc. (m, cm, mm, inch, in, ft); nullopt for an unknown unit.
std::optional<double> parse_length_unit(std::string_view unit);

// The source joints a map needs that `skeleton` lacks (empty when the map fits).
std::vector<std::string> missing_joints(const RigMap& map, const motion::SkeletonHierarchy& skeleton);

// `rig` is "auto", a built-in name or a map-file path. "auto" picks the first built-in map (in
// builtin_rig_names() order) whose joints all exist in the file; when none fits, BadInput at the
// BVH's ROOT line lists each candidate's missing joints ("unknown rig: ... pass --rig NAME or a map
// file").
RigMap select_rig_map(std::string_view rig, const BVHFile& bvh);

// A map bound to one skeleton's joint indices.
struct ResolvedRigMap {
    RigMap map;
    std::array<int, kSmplJointCount> a{};
    std::array<int, kSmplJointCount> b{};  // -1 for single-joint targets
    std::array<double, kSmplJointCount> t{};
    motion::Mat3 to_target{};  // source axes -> (left, up, forward), no scale
};

// Throws BadInput naming `source` (the BVH) or the map file line when a joint is missing, or when
// two SMPL joints joined by a bone land on the same source point (a zero-length bone would make
// HumanML3D's rotation features NaN; map one of them with lerp).
ResolvedRigMap resolve_rig_map(const RigMap& map, const motion::SkeletonHierarchy& skeleton,
                               const std::string& source);

// source: [T, skeleton joints, 3] in source units and axes -> [T, 22, 3] metres, Y up, left +X
// facing +Z.
motion::JointPositions apply_rig_map(const ResolvedRigMap& rig, const motion::JointPositions& source);

// FK of the file and apply_rig_map in one go.
motion::JointPositions bvh_to_smpl(const BVHFile& bvh, const RigMap& map);

}  // namespace phasefusion::io
