#include "io/joints_to_bvh.h"

#include <cmath>

#include "core/error.h"
#include "motion/euler.h"
#include "motion/rigid_fit.h"

namespace phasefusion::io {

BVHFile joints_to_bvh(const motion::JointPositions& joints, const motion::HmlSkeleton& sk,
                      const JointsToBVHOptions& options) {
    const motion::RigidFit fit            = motion::fit_rigid_skeleton(joints, sk);
    const std::vector<motion::Quat> local = motion::local_rotations(fit, sk);
    const int J = sk.n_joints(), T = joints.n_frames;
    std::vector<std::vector<int>> children(J);
    for (int j = 1; j < J; ++j) children[sk.parents[j]].push_back(j);
    const std::vector<motion::Vec3>& rest = fit.rest;

    BVHFile bvh;
    bvh.source        = "generated";
    bvh.n_frames      = T;
    bvh.frame_time    = 1.0 / options.fps;
    bvh.position_mode = PositionChannelMode::AddToOffset;
    const double s    = options.units_per_metre;
    // BVH needs parents before children; HumanML3D skeletons are ordered so, and we keep
    // depth-first file order by emitting each joint's subtree after it.
    std::vector<int> order, bvh_index(J, -1);
    std::vector<int> stack{0};
    while (!stack.empty()) {
        int j = stack.back();
        stack.pop_back();
        order.push_back(j);
        for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) stack.push_back(*it);
    }
    int column = 0;
    for (int j : order) {
        BVHJoint bj;
        bj.name   = sk.joint_names[j];
        bj.parent = j == 0 ? -1 : bvh_index[sk.parents[j]];
        bj.offset = j == 0 ? motion::Vec3{0, 0, 0} : rest[j] * s;
        if (j == 0) bj.channels = {BVHChannel::Xposition, BVHChannel::Yposition, BVHChannel::Zposition};
        bj.channels.insert(bj.channels.end(),
                           {BVHChannel::Zrotation, BVHChannel::Yrotation, BVHChannel::Xrotation});
        bj.first_channel = column;
        column += static_cast<int>(bj.channels.size());
        bvh_index[j] = static_cast<int>(bvh.joints.size());
        bvh.joints.push_back(bj);
        if (children[j].empty()) {
            BVHJoint end;
            end.name          = bj.name + "_End";
            end.parent        = bvh_index[j];
            end.offset        = sk.raw_offsets[j] * (0.1 * s);
            end.end_site      = true;
            end.first_channel = column;
            bvh.joints.push_back(end);
        }
    }
    bvh.n_channels = column;
    bvh.values.assign(static_cast<size_t>(T) * column, 0.0);

    for (int t = 0; t < T; ++t) {
        for (int j : order) {
            auto euler =
                motion::quat_to_euler(motion::EulerOrder::ZYX, local[static_cast<size_t>(t) * J + j]);
            double* row =
                &bvh.values[static_cast<size_t>(t) * column + bvh.joints[bvh_index[j]].first_channel];
            int k = 0;
            if (j == 0) {
                motion::Vec3 p = joints.at(t, 0) * s;
                row[k++] = p.x, row[k++] = p.y, row[k++] = p.z;
            }
            for (double a : euler) row[k++] = a;
        }
    }
    for (double v : bvh.values)
        PF_EXPECT_INPUT(std::isfinite(v), (Where{"", 0, "joints"}),
                        "the skeleton fit is not finite; check the input");
    return bvh;
}

}  // namespace phasefusion::io
