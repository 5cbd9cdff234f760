#include "io/joints_to_bvh.h"

#include <cmath>

#include "core/error.h"
#include "motion/euler.h"

namespace phasefusion::io {
namespace {

using motion::Mat3;
using motion::Quat;
using motion::Vec3;

// Columns e1 (primary), e2 (secondary made orthogonal), e1 x e2.
Mat3 frame_of(const Vec3& primary, const Vec3& secondary) {
    Vec3 e1 = motion::normalize(primary);
    Vec3 e2 = motion::normalize(secondary - e1 * motion::dot(secondary, e1));
    Vec3 e3 = motion::cross(e1, e2);
    return {{{e1.x, e2.x, e3.x}, {e1.y, e2.y, e3.y}, {e1.z, e2.z, e3.z}}};
}

Mat3 mul_transpose(const Mat3& a, const Mat3& b) {  // a * b^T
    Mat3 m{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[j][k];
    return m;
}

struct MultiChild {
    int primary = -1, left = -1, right = -1;  // children: the upward one, and the pair across
};

}  // namespace

BVHFile joints_to_bvh(const motion::JointPositions& joints, const motion::HmlSkeleton& sk,
                      const JointsToBVHOptions& options) {
    const int J = sk.n_joints(), T = joints.n_frames;
    PF_EXPECT_INPUT(joints.n_joints == J, (Where{"", 0, "joints"}), "the {} skeleton has {} joints, got {}",
                    sk.name, J, joints.n_joints);
    PF_EXPECT_INPUT(T >= 1, (Where{"", 0, "joints"}), "no frames");
    std::vector<std::vector<int>> children(J);
    for (int j = 1; j < J; ++j) children[sk.parents[j]].push_back(j);

    // Mean bone lengths and the T-pose.
    std::vector<double> length(J, 0.0);
    for (int j = 1; j < J; ++j) {
        for (int t = 0; t < T; ++t) {
            double l = motion::norm(joints.at(t, j) - joints.at(t, sk.parents[j]));
            PF_EXPECT_INPUT(l > 0 && std::isfinite(l), (Where{"", 0, "joints"}),
                            "frame {}: bone {} -> {} has zero or non-finite length; cannot fit a skeleton", t,
                            sk.joint_names[sk.parents[j]], sk.joint_names[j]);
            length[j] += l;
        }
        length[j] /= T;
    }
    std::vector<Vec3> rest(J);
    for (int j = 1; j < J; ++j) rest[j] = sk.raw_offsets[j] * length[j];

    std::vector<MultiChild> multi(J);
    for (int j = 0; j < J; ++j) {
        if (children[j].size() < 2) continue;
        MultiChild m;
        for (int c : children[j])
            if (m.primary < 0 && sk.raw_offsets[c].y > 0.5) m.primary = c;
        PF_CHECK(m.primary >= 0, "joint {} has no upward child", j);
        for (int c : children[j])
            if (c != m.primary) (m.left < 0 ? m.left : m.right) = c;
        multi[j] = m;
        // Rest offsets from frame 0, expressed in the frame-0 rotation of the T-pose fit.
        Mat3 f_rest = frame_of(rest[m.primary], rest[m.left] - rest[m.right]);
        auto d      = [&](int c) { return joints.at(0, c) - joints.at(0, j); };
        Mat3 f_act  = frame_of(d(m.primary), d(m.left) - d(m.right));
        Quat r0     = motion::matrix_to_quat(mul_transpose(f_act, f_rest));
        for (int c : children[j]) rest[c] = motion::qrot(motion::qconj(r0), d(c));
    }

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
        bj.offset = j == 0 ? Vec3{0, 0, 0} : rest[j] * s;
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

    std::vector<Quat> global(J);
    for (int t = 0; t < T; ++t) {
        for (int j : order) {
            Quat parent = j == 0 ? Quat{} : global[sk.parents[j]];
            if (multi[j].primary >= 0) {
                const MultiChild& m = multi[j];
                auto d              = [&](int c) { return joints.at(t, c) - joints.at(t, j); };
                Mat3 f_rest         = frame_of(rest[m.primary], rest[m.left] - rest[m.right]);
                Mat3 f_act          = frame_of(d(m.primary), d(m.left) - d(m.right));
                global[j]           = motion::matrix_to_quat(mul_transpose(f_act, f_rest));
            } else if (children[j].size() == 1) {
                int c        = children[j][0];
                Vec3 current = motion::qrot(parent, rest[c]);
                Vec3 wanted  = joints.at(t, c) - joints.at(t, j);
                global[j]    = motion::qnormalize(motion::qmul(motion::qbetween(current, wanted), parent));
            } else {
                global[j] = parent;
            }
            Quat local = motion::qmul(motion::qconj(parent), global[j]);
            auto euler = motion::quat_to_euler(motion::EulerOrder::ZYX, local);
            double* row =
                &bvh.values[static_cast<size_t>(t) * column + bvh.joints[bvh_index[j]].first_channel];
            int k = 0;
            if (j == 0) {
                Vec3 p   = joints.at(t, 0) * s;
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
