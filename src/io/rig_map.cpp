#include "io/rig_map.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parse.h"

namespace phasefusion::io {
namespace {

constexpr std::array<std::string_view, kSmplJointCount> kSmplNames = {
    "pelvis",     "L_hip",      "R_hip",   "spine1",  "L_knee",  "R_knee",   "spine2",   "L_ankle",
    "R_ankle",    "spine3",     "L_foot",  "R_foot",  "neck",    "L_collar", "R_collar", "head",
    "L_shoulder", "R_shoulder", "L_elbow", "R_elbow", "L_wrist", "R_wrist"};

constexpr std::array<int, kSmplJointCount> kSmplParents = {-1, 0, 0, 0, 1,  2,  3,  4,  5,  6,  7,
                                                           8,  9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

std::vector<std::string_view> split_words(std::string_view line) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        size_t start = i;
        while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

int smpl_index(std::string_view name) {
    for (int i = 0; i < kSmplJointCount; ++i)
        if (iequals(kSmplNames[i], name)) return i;
    return -1;
}

std::optional<AxisDirection> parse_axis(std::string_view text) {
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    for (AxisDirection a : {AxisDirection::PosX, AxisDirection::NegX, AxisDirection::PosY,
                            AxisDirection::NegY, AxisDirection::PosZ, AxisDirection::NegZ})
        if (iequals(to_string(a), text)) return a;
    return std::nullopt;
}

motion::Vec3 axis_vector(AxisDirection a) {
    double s = (static_cast<int>(a) % 2 == 0) ? 1.0 : -1.0;
    int i    = static_cast<int>(a) / 2;
    motion::Vec3 v;
    (i == 0 ? v.x : i == 1 ? v.y : v.z) = s;
    return v;
}

// One line of a built-in map: "target source" or "target lerp a b t".
struct Entry {
    Entry(std::string_view target_, std::string_view a_) : target(target_), a(a_) {}
    Entry(std::string_view target_, std::string_view a_, std::string_view b_, double t_)
        : target(target_), a(a_), b(b_), t(t_) {}
    std::string_view target, a, b;
    double t = 0;
};

RigMap make_map(std::string name, double metres_per_unit, std::initializer_list<Entry> entries) {
    RigMap map;
    map.name            = std::move(name);
    map.origin          = "built-in";
    map.metres_per_unit = metres_per_unit;
    for (const Entry& e : entries) {
        int i = smpl_index(e.target);
        PF_CHECK(i >= 0, "built-in map {}: unknown target {}", map.name, e.target);
        map.joints[i] = RigSource{std::string(e.a), std::string(e.b), e.t, 0};
    }
    for (int i = 0; i < kSmplJointCount; ++i)
        PF_CHECK(!map.joints[i].a.empty(), "built-in map {} lacks {}", map.name, kSmplNames[i]);
    return map;
}

// Built-in choices. Spine points follow SMPL's proportions: measured from the pelvis along the
// pelvis-neck distance, spine1 sits at about 0.21, spine2 0.48, spine3 0.58 (SMPL's template).
const std::vector<RigMap>& builtin_maps() {
    static const std::vector<RigMap> maps = [] {
        std::vector<RigMap> out;
        // Bandai: Hips-Spine 15.7, Spine-Chest 9.0, Chest-Neck 16.4 cm (pelvis-neck 41.1): Spine is at
        // 0.38 and Chest at 0.60, so spine1/spine2 are midpoints of the two lower bones.
        out.push_back(make_map("bandai", 0.01,
                               {{"pelvis", "Hips"},
                                {"L_hip", "UpperLeg_L"},
                                {"R_hip", "UpperLeg_R"},
                                {"spine1", "Hips", "Spine", 0.5},
                                {"L_knee", "LowerLeg_L"},
                                {"R_knee", "LowerLeg_R"},
                                {"spine2", "Spine", "Chest", 0.5},
                                {"L_ankle", "Foot_L"},
                                {"R_ankle", "Foot_R"},
                                {"spine3", "Chest"},
                                {"L_foot", "Toes_L"},
                                {"R_foot", "Toes_R"},
                                {"neck", "Neck"},
                                {"L_collar", "Shoulder_L"},
                                {"R_collar", "Shoulder_R"},
                                {"head", "Head"},
                                {"L_shoulder", "UpperArm_L"},
                                {"R_shoulder", "UpperArm_R"},
                                {"L_elbow", "LowerArm_L"},
                                {"R_elbow", "LowerArm_R"},
                                {"L_wrist", "Hand_L"},
                                {"R_wrist", "Hand_R"}}));
        // CC_Base: Hip-Waist 7.9, -Spine01 12.5, -Spine02 27.2, -NeckTwist01 54.6 cm: Spine01 (0.23) and
        // Spine02 (0.50) are spine1/spine2; spine3 is a fifth of the way up Spine02-NeckTwist01 (0.60).
        // The thighs hang from CC_Base_Pelvis, which coincides with CC_Base_Hip.
        out.push_back(make_map(
            "cc_base", 0.01,
            {{"pelvis", "CC_Base_Pelvis"},         {"L_hip", "CC_Base_L_Thigh"},
             {"R_hip", "CC_Base_R_Thigh"},         {"spine1", "CC_Base_Spine01"},
             {"L_knee", "CC_Base_L_Calf"},         {"R_knee", "CC_Base_R_Calf"},
             {"spine2", "CC_Base_Spine02"},        {"L_ankle", "CC_Base_L_Foot"},
             {"R_ankle", "CC_Base_R_Foot"},        {"spine3", "CC_Base_Spine02", "CC_Base_NeckTwist01", 0.2},
             {"L_foot", "CC_Base_L_ToeBase"},      {"R_foot", "CC_Base_R_ToeBase"},
             {"neck", "CC_Base_NeckTwist01"},      {"L_collar", "CC_Base_L_Clavicle"},
             {"R_collar", "CC_Base_R_Clavicle"},   {"head", "CC_Base_Head"},
             {"L_shoulder", "CC_Base_L_Upperarm"}, {"R_shoulder", "CC_Base_R_Upperarm"},
             {"L_elbow", "CC_Base_L_Forearm"},     {"R_elbow", "CC_Base_R_Forearm"},
             {"L_wrist", "CC_Base_L_Hand"},        {"R_wrist", "CC_Base_R_Hand"}}));
        // cgspeed CMU: LowerBack sits on Hips, and Neck and LeftShoulder on Spine1 (zero OFFSETs), so
        // spine1, neck and the collars are lerps that keep every SMPL bone at a non-zero length.
        out.push_back(make_map("cmu", 0.0254 / 0.45,
                               {{"pelvis", "Hips"},
                                {"L_hip", "LeftUpLeg"},
                                {"R_hip", "RightUpLeg"},
                                {"spine1", "LowerBack", "Spine", 0.5},
                                {"L_knee", "LeftLeg"},
                                {"R_knee", "RightLeg"},
                                {"spine2", "Spine"},
                                {"L_ankle", "LeftFoot"},
                                {"R_ankle", "RightFoot"},
                                {"spine3", "Spine1"},
                                {"L_foot", "LeftToeBase"},
                                {"R_foot", "RightToeBase"},
                                {"neck", "Neck", "Head", 0.5},
                                {"L_collar", "LeftShoulder", "LeftArm", 0.5},
                                {"R_collar", "RightShoulder", "RightArm", 0.5},
                                {"head", "Head"},
                                {"L_shoulder", "LeftArm"},
                                {"R_shoulder", "RightArm"},
                                {"L_elbow", "LeftForeArm"},
                                {"R_elbow", "RightForeArm"},
                                {"L_wrist", "LeftHand"},
                                {"R_wrist", "RightHand"}}));
        out.push_back(
            make_map("mixamo", 0.01,
                     {{"pelvis", "Hips"},         {"L_hip", "LeftUpLeg"},       {"R_hip", "RightUpLeg"},
                      {"spine1", "Spine"},        {"L_knee", "LeftLeg"},        {"R_knee", "RightLeg"},
                      {"spine2", "Spine1"},       {"L_ankle", "LeftFoot"},      {"R_ankle", "RightFoot"},
                      {"spine3", "Spine2"},       {"L_foot", "LeftToeBase"},    {"R_foot", "RightToeBase"},
                      {"neck", "Neck"},           {"L_collar", "LeftShoulder"}, {"R_collar", "RightShoulder"},
                      {"head", "Head"},           {"L_shoulder", "LeftArm"},    {"R_shoulder", "RightArm"},
                      {"L_elbow", "LeftForeArm"}, {"R_elbow", "RightForeArm"},  {"L_wrist", "LeftHand"},
                      {"R_wrist", "RightHand"}}));
        // Our own export (phasefusion export): the 22 SMPL joints under their own names, cm.
        RigMap smpl;
        smpl.name            = "smpl";
        smpl.origin          = "built-in";
        smpl.metres_per_unit = 0.01;
        for (int i = 0; i < kSmplJointCount; ++i)
            smpl.joints[i] = RigSource{std::string(kSmplNames[i]), "", 0, 0};
        out.push_back(std::move(smpl));
        return out;
    }();
    return maps;
}

// The skeleton joint `name` refers to: an exact match first, else a joint whose name is
// "namespace:name" (Mixamo's mixamorig:, Maya references).
int find_source_joint(const motion::SkeletonHierarchy& skeleton, std::string_view name) {
    int exact = skeleton.find(name);
    if (exact >= 0) return exact;
    for (int j = 0; j < skeleton.n_joints(); ++j) {
        std::string_view n = skeleton.names[j];
        size_t colon       = n.rfind(':');
        if (colon != std::string_view::npos && n.substr(colon + 1) == name) return j;
    }
    return -1;
}

std::string join_limited(const std::vector<std::string>& names, size_t limit) {
    std::string out;
    for (size_t i = 0; i < names.size() && i < limit; ++i) out += (i ? ", " : "") + names[i];
    if (names.size() > limit) out += fmt::format(" and {} more", names.size() - limit);
    return out;
}

}  // namespace

const std::array<std::string_view, kSmplJointCount>& smpl_joint_names() {
    return kSmplNames;
}
const std::array<int, kSmplJointCount>& smpl_parents() {
    return kSmplParents;
}

std::string_view to_string(AxisDirection axis) {
    constexpr std::array<std::string_view, 6> names = {"x", "-x", "y", "-y", "z", "-z"};
    return names[static_cast<int>(axis)];
}

const std::vector<std::string>& builtin_rig_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> out;
        for (const RigMap& m : builtin_maps()) out.push_back(m.name);
        return out;
    }();
    return names;
}

RigMap builtin_rig_map(std::string_view name) {
    for (const RigMap& m : builtin_maps())
        if (m.name == name) return m;
    PF_FAIL_INPUT((Where{"", 0, "--rig"}), "unknown built-in rig '{}': expected auto, {} or a map file", name,
                  join_limited(builtin_rig_names(), 10));
}

std::optional<double> parse_length_unit(std::string_view unit) {
    if (iequals(unit, "m")) return 1.0;
    if (iequals(unit, "cm")) return 0.01;
    if (iequals(unit, "mm")) return 0.001;
    if (iequals(unit, "inch") || iequals(unit, "in")) return 0.0254;
    if (iequals(unit, "ft")) return 0.3048;
    return std::nullopt;
}

RigMap parse_rig_map(std::string_view text, const std::string& source) {
    RigMap map;
    map.origin = source;
    map.name   = std::filesystem::path(source).stem().string();
    std::array<bool, kSmplJointCount> seen{};
    bool have_forward = false, have_scale = false;
    long line_no = 0;
    for (size_t start = 0; start < text.size();) {
        size_t end = text.find('\n', start);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(start, end - start);
        start                 = end + 1;
        ++line_no;
        if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
        std::vector<std::string_view> w = split_words(line);
        if (w.empty()) continue;
        const Where where{source, line_no, ""};
        const auto key = w[0];
        if (key == "name" || key == "units" || key == "scale" || key == "up" || key == "forward") {
            PF_EXPECT_INPUT(w.size() == 2, where, "'{}' takes one value, found {}", key, w.size() - 1);
            if (key == "name") {
                map.name = std::string(w[1]);
            } else if (key == "units" || key == "scale") {
                PF_EXPECT_INPUT(!have_scale, where, "units/scale given twice: keep one");
                if (key == "units") {
                    auto m = parse_length_unit(w[1]);
                    PF_EXPECT_INPUT(m.has_value(), where,
                                    "unknown unit '{}': expected m, cm, mm, inch or ft "
                                    "(or 'scale METRES_PER_UNIT')",
                                    w[1]);
                    map.metres_per_unit = *m;
                } else {
                    map.metres_per_unit = parse_double(w[1], where, 1e-9, 1e9);
                }
                have_scale = true;
            } else {
                auto a = parse_axis(w[1]);
                PF_EXPECT_INPUT(a.has_value(), where, "'{}' must be x, y, z, -x, -y or -z, found '{}'", key,
                                w[1]);
                (key == "up" ? map.up : map.forward) = *a;
                if (key == "forward") have_forward = true;
            }
            continue;
        }
        int target = smpl_index(key);
        PF_EXPECT_INPUT(
            target >= 0, where,
            "unknown target joint or setting '{}': expected one of name, units, scale, up, forward or "
            "an SMPL joint ({})",
            key, join_limited(std::vector<std::string>(kSmplNames.begin(), kSmplNames.end()), 22));
        PF_EXPECT_INPUT(!seen[target], where, "'{}' is mapped twice", kSmplNames[target]);
        seen[target] = true;
        RigSource& s = map.joints[target];
        s.line       = line_no;
        if (w.size() >= 2 && w[1] == "lerp") {
            PF_EXPECT_INPUT(w.size() == 5, where, "write '{} lerp JOINT_A JOINT_B T' (T from 0 to 1)", key);
            s.a = std::string(w[2]);
            s.b = std::string(w[3]);
            s.t = parse_double(w[4], where, 0.0, 1.0);
        } else {
            PF_EXPECT_INPUT(w.size() == 2, where, "write '{} JOINT' or '{} lerp JOINT_A JOINT_B T'", key,
                            key);
            s.a = std::string(w[1]);
        }
    }
    if (!have_forward && (map.up == AxisDirection::PosZ || map.up == AxisDirection::NegZ))
        map.forward = map.up == AxisDirection::PosZ ? AxisDirection::NegY : AxisDirection::PosY;
    std::vector<std::string> missing;
    for (int i = 0; i < kSmplJointCount; ++i)
        if (!seen[i]) missing.emplace_back(kSmplNames[i]);
    PF_EXPECT_INPUT(missing.empty(), (Where{source, 0, ""}),
                    "the map does not say where {} come from: add a line 'TARGET SOURCE_JOINT' for each",
                    join_limited(missing, 22));
    PF_EXPECT_INPUT(std::abs(motion::dot(axis_vector(map.up), axis_vector(map.forward))) < 0.5,
                    (Where{source, 0, ""}), "up ({}) and forward ({}) must be different axes",
                    to_string(map.up), to_string(map.forward));
    return map;
}

RigMap read_rig_map(const std::filesystem::path& path) {
    return parse_rig_map(read_file(path), path.string());
}

std::vector<std::string> missing_joints(const RigMap& map, const motion::SkeletonHierarchy& skeleton) {
    std::vector<std::string> missing;
    auto need = [&](const std::string& name) {
        if (!name.empty() && find_source_joint(skeleton, name) < 0 &&
            std::find(missing.begin(), missing.end(), name) == missing.end())
            missing.push_back(name);
    };
    for (const RigSource& s : map.joints) {
        need(s.a);
        need(s.b);
    }
    return missing;
}

RigMap select_rig_map(std::string_view rig, const BVHFile& bvh) {
    if (rig != "auto") {
        for (const std::string& name : builtin_rig_names())
            if (rig == name) return builtin_rig_map(name);
        PF_EXPECT_INPUT(std::filesystem::is_regular_file(std::filesystem::path(rig)), (Where{"", 0, "--rig"}),
                        "unknown rig '{}': expected auto, {} or the path of a map file", rig,
                        join_limited(builtin_rig_names(), 10));
        return read_rig_map(std::filesystem::path(rig));
    }
    motion::SkeletonHierarchy skeleton = bvh_skeleton(bvh, false);
    std::string report;
    for (const RigMap& m : builtin_maps()) {
        std::vector<std::string> missing = missing_joints(m, skeleton);
        if (missing.empty()) return m;
        report +=
            fmt::format("{}{}: missing {}", report.empty() ? "" : "; ", m.name, join_limited(missing, 4));
    }
    PF_FAIL_INPUT(
        (Where{bvh.source, bvh.joints.empty() ? 0 : bvh.joints[0].line, ""}),
        "unknown rig: no built-in map fits this skeleton (root '{}'; {}): pass --rig NAME or a map file",
        bvh.joints.empty() ? "" : bvh.joints[0].name, report);
}

ResolvedRigMap resolve_rig_map(const RigMap& map, const motion::SkeletonHierarchy& skeleton,
                               const std::string& source) {
    skeleton.validate();
    ResolvedRigMap r;
    r.map = map;
    for (int i = 0; i < kSmplJointCount; ++i) {
        const RigSource& s = map.joints[i];
        // A map file's line is where to fix a wrong name; for built-in maps it is the BVH.
        const Where where = s.line > 0 ? Where{map.origin, s.line, ""} : Where{source, 0, ""};
        auto find         = [&](const std::string& name) {
            int j = find_source_joint(skeleton, name);
            PF_EXPECT_INPUT(j >= 0, where, "rig map '{}': {} needs joint '{}', which {} does not have{}",
                                    map.name, kSmplNames[i], name, source,
                            map.origin == "built-in" ? " (pass --rig NAME or a map file)" : "");
            return j;
        };
        r.a[i] = find(s.a);
        r.b[i] = s.b.empty() ? -1 : find(s.b);
        r.t[i] = s.b.empty() ? 0.0 : s.t;
    }

    const motion::Vec3 up = axis_vector(map.up), forward = axis_vector(map.forward);
    PF_EXPECT_INPUT(std::abs(motion::dot(up, forward)) < 0.5, (Where{map.origin, 0, ""}),
                    "rig map '{}': up ({}) and forward ({}) must be different axes", map.name,
                    to_string(map.up), to_string(map.forward));
    const motion::Vec3 left = motion::cross(up, forward);
    r.to_target = {{{left.x, left.y, left.z}, {up.x, up.y, up.z}, {forward.x, forward.y, forward.z}}};

    // Zero-length SMPL bones in the rest pose stay zero in every frame (both ends ride the same source
    // joint), and HumanML3D's IK divides by bone length.
    motion::JointPositions rest   = rest_positions(skeleton);
    motion::JointPositions mapped = apply_rig_map(r, rest);  // metres
    double extent                 = 0;
    for (int i = 0; i < kSmplJointCount; ++i)
        extent = std::max(extent, motion::norm(mapped.at(0, i) - mapped.at(0, 0)));
    for (int i = 1; i < kSmplJointCount; ++i) {
        const int p = kSmplParents[i];
        if (motion::norm(mapped.at(0, i) - mapped.at(0, p)) > 1e-6 * std::max(extent, 1e-9)) continue;
        const RigSource& s = map.joints[i];
        const Where where  = s.line > 0 ? Where{map.origin, s.line, ""} : Where{source, 0, ""};
        PF_FAIL_INPUT(
            where,
            "rig map '{}': {} and its parent {} fall on the same point of the skeleton ({} and {}): map "
            "one of them with 'lerp' so the bone between them has a length",
            map.name, kSmplNames[i], kSmplNames[p], map.joints[i].a, map.joints[p].a);
    }
    return r;
}

motion::JointPositions apply_rig_map(const ResolvedRigMap& rig, const motion::JointPositions& source) {
    motion::JointPositions out(source.n_frames, kSmplJointCount);
    const motion::Mat3& m = rig.to_target;
    const double scale    = rig.map.metres_per_unit;
    for (int t = 0; t < source.n_frames; ++t) {
        for (int i = 0; i < kSmplJointCount; ++i) {
            PF_CHECK(rig.a[i] < source.n_joints && rig.b[i] < source.n_joints,
                     "map bound to another skeleton");
            motion::Vec3 p = source.at(t, rig.a[i]);
            if (rig.b[i] >= 0) p = p + (source.at(t, rig.b[i]) - p) * rig.t[i];
            p = p * scale;
            out.set(
                t, i,
                {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z, m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z,
                 m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z});
        }
    }
    return out;
}

motion::JointPositions bvh_to_smpl(const BVHFile& bvh, const RigMap& map) {
    ResolvedRigMap rig = resolve_rig_map(map, bvh_skeleton(bvh, false), bvh.source);
    return apply_rig_map(rig, bvh_positions(bvh, false));
}

}  // namespace phasefusion::io
