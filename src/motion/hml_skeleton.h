#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "motion/quaternion.h"

namespace phasefusion::motion {

// The skeleton definitions HumanML3D's feature code runs on (paramUtil.py and the parameters of the
// motion_representation notebook), plus the target skeleton every clip is re-lengthened to.
struct HmlSkeleton {
    std::string name;  // "t2m" (HumanML3D, 22 SMPL joints) or "kit" (KIT-ML, 21 MMM joints)
    std::vector<std::string> joint_names;
    std::vector<int> parents;       // -1 for the root; parents[j] < j
    std::vector<Vec3> raw_offsets;  // axis-aligned unit directions of each bone
    std::vector<std::vector<int>> kinematic_chain;
    std::array<int, 4> face_joint_indx;  // as written in the reference: r_hip, l_hip, sdr_r, sdr_l
    std::array<int, 2> fid_l, fid_r;     // foot-contact joints: columns fid_l..., then fid_r...
    int l_idx1, l_idx2;                  // leg bones whose length sets the uniform scale
    double feet_thre;                    // squared per-frame displacement threshold, data units
    double fps;
    std::string units;  // "m" (t2m) or "mm" (kit)
    // Target offsets (raw_offset * bone length) of the reference skeleton: t2m from HumanML3D's
    // joints/000021 frame 0; kit is the golden folder's stand-in (the official 03950_gt is unpublished).
    std::vector<Vec3> target_offsets;

    int n_joints() const { return static_cast<int>(parents.size()); }
    int feature_dim() const { return 8 + (n_joints() - 1) * 9 + n_joints() * 3; }
};

const HmlSkeleton& t2m_skeleton();
const HmlSkeleton& kit_skeleton();
// "t2m" | "kit"; throws BadInput naming `flag` otherwise.
const HmlSkeleton& skeleton_by_name(std::string_view name, std::string_view flag = "--skeleton");

}  // namespace phasefusion::motion
