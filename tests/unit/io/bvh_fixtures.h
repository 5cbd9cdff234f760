#pragma once

// Tiny BVH texts built in the tests (never committed files): a named tree with rest offsets and
// zero motion, for rig-map and writer tests that need a specific skeleton.

#include <fmt/format.h>

#include <string>
#include <vector>

#include "motion/quaternion.h"

namespace phasefusion::test {

struct FixtureJoint {
    std::string name;
    int parent;  // index into the list, -1 for the root (first)
    motion::Vec3 offset;
};

// Root with 6 channels (Xposition Yposition Zposition Zrotation Xrotation Yrotation), every other
// joint 3 rotation channels, an End Site under each leaf, and n_frames lines of zeros (so Auto reads
// the root channels as a displacement from the root OFFSET: the rest pose in every frame).
inline std::string fixture_bvh(const std::vector<FixtureJoint>& joints, int n_frames) {
    std::string out = "HIERARCHY\n";
    std::vector<int> depth(joints.size());
    auto has_child = [&](size_t j) {
        for (const auto& k : joints)
            if (k.parent == static_cast<int>(j)) return true;
        return false;
    };
    // Emit in the given order, which must be depth-first (children right after their parent's subtree start).
    std::vector<int> open;
    for (size_t j = 0; j < joints.size(); ++j) {
        const auto& joint = joints[j];
        while (!open.empty() && open.back() != joint.parent) {
            out += std::string(open.size() - 1, '\t') + "}\n";
            open.pop_back();
        }
        std::string ind(open.size(), '\t');
        out += ind + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + ind + "{\n";
        out += ind + fmt::format("\tOFFSET {} {} {}\n", joint.offset.x, joint.offset.y, joint.offset.z);
        out += ind + (joint.parent < 0
                          ? "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                          : "\tCHANNELS 3 Zrotation Xrotation Yrotation\n");
        if (!has_child(j))
            out += ind + "\tEnd Site\n" + ind + "\t{\n" + ind + "\t\tOFFSET 0 0 1\n" + ind + "\t}\n";
        open.push_back(static_cast<int>(j));
    }
    while (!open.empty()) {
        out += std::string(open.size() - 1, '\t') + "}\n";
        open.pop_back();
    }
    out += fmt::format("MOTION\nFrames: {}\nFrame Time: 0.0333333\n", n_frames);
    for (int f = 0; f < n_frames; ++f) {
        out += "0";
        for (size_t c = 1; c < 3 * joints.size() + 3; ++c) out += " 0";
        out += "\n";
    }
    return out;
}

// A humanoid in a T-pose facing +Z (left at +X), cm, named as Mixamo (Spine, Spine1, Spine2) or
// cgspeed CMU (LowerBack, Spine, Spine1, Neck, Neck1, with zero OFFSETs where cgspeed has them),
// each name prefixed with `prefix` ("mixamorig:").
inline std::vector<FixtureJoint> humanoid(const std::string& prefix, bool cgspeed) {
    auto n = [&](const char* s) { return prefix + s; };
    std::vector<FixtureJoint> j;
    j.push_back({n("Hips"), -1, {0, 100, 0}});
    j.push_back({n("LeftUpLeg"), 0, {9, -5, 0}});
    j.push_back({n("LeftLeg"), 1, {0, -45, 0}});
    j.push_back({n("LeftFoot"), 2, {0, -42, 0}});
    j.push_back({n("LeftToeBase"), 3, {0, -6, 12}});
    j.push_back({n("RightUpLeg"), 0, {-9, -5, 0}});
    j.push_back({n("RightLeg"), 5, {0, -45, 0}});
    j.push_back({n("RightFoot"), 6, {0, -42, 0}});
    j.push_back({n("RightToeBase"), 7, {0, -6, 12}});
    int spine_top = 0;
    if (cgspeed) {
        j.push_back({n("LowerBack"), 0, {0, 0, 0}});
        j.push_back({n("Spine"), 9, {0, 12, 0}});
        j.push_back({n("Spine1"), 10, {0, 12, 0}});
        spine_top = 11;
        j.push_back({n("Neck"), spine_top, {0, 0, 0}});
        j.push_back({n("Neck1"), 12, {0, 10, 0}});
        j.push_back({n("Head"), 13, {0, 10, 0}});
    } else {
        j.push_back({n("Spine"), 0, {0, 10, 0}});
        j.push_back({n("Spine1"), 9, {0, 12, 0}});
        j.push_back({n("Spine2"), 10, {0, 10, 0}});
        spine_top = 11;
        j.push_back({n("Neck"), spine_top, {0, 18, 0}});
        j.push_back({n("Head"), 12, {0, 10, 0}});
    }
    const int s = spine_top;
    j.push_back({n("LeftShoulder"), s, {cgspeed ? 0.0 : 5.0, cgspeed ? 0.0 : 12.0, 0}});
    const int ls = static_cast<int>(j.size()) - 1;
    j.push_back({n("LeftArm"), ls, {12, 2, 0}});
    j.push_back({n("LeftForeArm"), ls + 1, {28, 0, 0}});
    j.push_back({n("LeftHand"), ls + 2, {25, 0, 0}});
    j.push_back({n("RightShoulder"), s, {cgspeed ? 0.0 : -5.0, cgspeed ? 0.0 : 12.0, 0}});
    const int rs = static_cast<int>(j.size()) - 1;
    j.push_back({n("RightArm"), rs, {-12, 2, 0}});
    j.push_back({n("RightForeArm"), rs + 1, {-28, 0, 0}});
    j.push_back({n("RightHand"), rs + 2, {-25, 0, 0}});
    return j;
}

}  // namespace phasefusion::test
