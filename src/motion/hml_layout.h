#pragma once

#include <string>
#include <vector>

namespace phasefusion::motion {

// A contiguous run of feature columns [begin, begin + size).
struct Slice {
    int begin = 0;
    int size  = 0;
    int end() const { return begin + size; }
};

// HumanML3D's per-frame feature vector, addressed by named slices instead of literal offsets.
// 263 columns for 22 joints (t2m), 251 for 21 (kit):
//   root_rot_velocity (1): half the yaw increment per frame (reference quirk), radians
//   root_linear_velocity (2): x, z per frame, in the root's heading frame
//   root_y (1): root height above the floor
//   ric ((J-1) x 3): joints 1..J-1 relative to the root's xz, rotated into its heading frame
//   rot6d ((J-1) x 6): local joint rotations, first two matrix columns
//   local_velocity (J x 3): per-frame joint displacement in the heading frame
//   foot_contact (4): fid_l then fid_r
struct HmlLayout {
    int n_joints = 0;
    Slice root_rot_velocity, root_linear_velocity, root_y, ric, rot6d, local_velocity, foot_contact;
    int dim = 0;

    explicit HmlLayout(int joints);

    // The slice that holds `column` and its name, for messages such as "ric, frame 17, column 12".
    std::string describe_column(int column) const;
    std::vector<std::pair<std::string, Slice>> named_slices() const;
};

}  // namespace phasefusion::motion
