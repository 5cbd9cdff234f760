#include "motion/rigid_fit.h"

#include <cmath>

#include "core/error.h"

namespace phasefusion::motion {
namespace {

// Columns e1 (primary), e2 (secondary made orthogonal), e1 x e2.
Mat3 frame_of(const Vec3& primary, const Vec3& secondary) {
    Vec3 e1 = normalize(primary);
    Vec3 e2 = normalize(secondary - e1 * dot(secondary, e1));
    Vec3 e3 = cross(e1, e2);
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

std::vector<std::vector<int>> children_of(const HmlSkeleton& sk) {
    std::vector<std::vector<int>> children(sk.n_joints());
    for (int j = 1; j < sk.n_joints(); ++j) children[sk.parents[j]].push_back(j);
    return children;
}

std::vector<double> mean_bone_lengths(const JointPositions& joints, const HmlSkeleton& sk) {
    const int J = sk.n_joints(), T = joints.n_frames;
    std::vector<double> length(J, 0.0);
    for (int j = 1; j < J; ++j) {
        for (int t = 0; t < T; ++t) {
            double l = norm(joints.at(t, j) - joints.at(t, sk.parents[j]));
            PF_EXPECT_INPUT(l > 0 && std::isfinite(l), (Where{"", 0, "joints"}),
                            "frame {}: bone {} -> {} has zero or non-finite length; cannot fit a skeleton", t,
                            sk.joint_names[sk.parents[j]], sk.joint_names[j]);
            length[j] += l;
        }
        length[j] /= T;
    }
    return length;
}

}  // namespace

namespace {

RigidFit fit_with_rest(const JointPositions& joints, const HmlSkeleton& sk, const std::vector<Vec3>* given) {
    const int J = sk.n_joints(), T = joints.n_frames;
    PF_EXPECT_INPUT(joints.n_joints == J, (Where{"", 0, "joints"}), "the {} skeleton has {} joints, got {}",
                    sk.name, J, joints.n_joints);
    PF_EXPECT_INPUT(T >= 1, (Where{"", 0, "joints"}), "no frames");
    PF_CHECK(!given || static_cast<int>(given->size()) == J, "{} rest offsets for {} joints", given->size(),
             J);
    const auto children = children_of(sk);

    RigidFit fit;
    fit.n_frames = T;
    fit.n_joints = J;
    fit.rest.assign(J, Vec3{});
    if (given) {
        fit.rest = *given;
    } else {
        const std::vector<double> length = mean_bone_lengths(joints, sk);
        for (int j = 1; j < J; ++j) fit.rest[j] = sk.raw_offsets[j] * length[j];
    }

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
        if (given) continue;
        // Rest offsets from frame 0, expressed in the frame-0 rotation of the T-pose fit.
        Mat3 f_rest = frame_of(fit.rest[m.primary], fit.rest[m.left] - fit.rest[m.right]);
        auto d      = [&](int c) { return joints.at(0, c) - joints.at(0, j); };
        Mat3 f_act  = frame_of(d(m.primary), d(m.left) - d(m.right));
        Quat r0     = matrix_to_quat(mul_transpose(f_act, f_rest));
        for (int c : children[j]) fit.rest[c] = qrot(qconj(r0), d(c));
    }

    fit.root.resize(T);
    fit.global.resize(static_cast<size_t>(T) * J);
    for (int t = 0; t < T; ++t) {
        fit.root[t] = joints.at(t, 0);
        // Parents come before children in HumanML3D's joint order.
        for (int j = 0; j < J; ++j) {
            const Quat parent = j == 0 ? Quat{} : fit.rotation(t, sk.parents[j]);
            Quat& global      = fit.rotation(t, j);
            if (multi[j].primary >= 0) {
                const MultiChild& m = multi[j];
                auto d              = [&](int c) { return joints.at(t, c) - joints.at(t, j); };
                Mat3 f_rest         = frame_of(fit.rest[m.primary], fit.rest[m.left] - fit.rest[m.right]);
                Mat3 f_act          = frame_of(d(m.primary), d(m.left) - d(m.right));
                global              = matrix_to_quat(mul_transpose(f_act, f_rest));
            } else if (children[j].size() == 1) {
                const int c        = children[j][0];
                const Vec3 current = qrot(parent, fit.rest[c]);
                const Vec3 wanted  = joints.at(t, c) - joints.at(t, j);
                global             = qnormalize(qmul(qbetween(current, wanted), parent));
            } else {
                global = parent;
            }
        }
    }
    return fit;
}

}  // namespace

RigidFit fit_rigid_skeleton(const JointPositions& joints, const HmlSkeleton& sk) {
    return fit_with_rest(joints, sk, nullptr);
}

RigidFit fit_rigid_skeleton(const JointPositions& joints, const HmlSkeleton& sk,
                            const std::vector<Vec3>& rest) {
    return fit_with_rest(joints, sk, &rest);
}

std::vector<Quat> local_rotations(const RigidFit& fit, const HmlSkeleton& sk) {
    std::vector<Quat> local(fit.global.size());
    for (int t = 0; t < fit.n_frames; ++t)
        for (int j = 0; j < fit.n_joints; ++j) {
            const Quat parent = j == 0 ? Quat{} : fit.rotation(t, sk.parents[j]);
            local[static_cast<size_t>(t) * fit.n_joints + j] = qmul(qconj(parent), fit.rotation(t, j));
        }
    return local;
}

void set_local_rotations(RigidFit& fit, const std::vector<Quat>& local, const HmlSkeleton& sk) {
    PF_CHECK(local.size() == fit.global.size(), "{} local rotations for {}", local.size(), fit.global.size());
    for (int t = 0; t < fit.n_frames; ++t)
        for (int j = 0; j < fit.n_joints; ++j) {
            const Quat parent  = j == 0 ? Quat{} : fit.rotation(t, sk.parents[j]);
            fit.rotation(t, j) = qnormalize(qmul(parent, local[static_cast<size_t>(t) * fit.n_joints + j]));
        }
}

bool has_rigid_fit(const JointPositions& joints, const HmlSkeleton& sk) {
    if (joints.n_joints != sk.n_joints() || joints.n_frames < 1) return false;
    for (int t = 0; t < joints.n_frames; ++t)
        for (int j = 1; j < sk.n_joints(); ++j) {
            const double l = norm(joints.at(t, j) - joints.at(t, sk.parents[j]));
            if (!(l > 0) || !std::isfinite(l)) return false;
        }
    return true;
}

JointPositions forward_kinematics(const RigidFit& fit, const HmlSkeleton& sk) {
    PF_CHECK(fit.n_joints == sk.n_joints(), "a fit of {} joints on the {} skeleton", fit.n_joints, sk.name);
    JointPositions out(fit.n_frames, fit.n_joints);
    for (int t = 0; t < fit.n_frames; ++t) {
        out.set(t, 0, fit.root[t]);
        for (int j = 1; j < fit.n_joints; ++j) {
            const int p = sk.parents[j];
            out.set(t, j, out.at(t, p) + qrot(fit.rotation(t, p), fit.rest[j]));
        }
    }
    return out;
}

JointPositions rigid_joints(const JointPositions& joints, const HmlSkeleton& sk) {
    return forward_kinematics(fit_rigid_skeleton(joints, sk), sk);
}

}  // namespace phasefusion::motion
