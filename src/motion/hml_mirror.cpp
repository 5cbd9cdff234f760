#include "motion/hml_mirror.h"

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::motion {

std::vector<int> mirror_joint_map(const HmlSkeleton& s) {
    std::vector<int> map(static_cast<size_t>(s.n_joints()));
    for (int j = 0; j < s.n_joints(); ++j) map[static_cast<size_t>(j)] = j;
    PF_CHECK(s.kinematic_chain.size() >= 5, "skeleton {} has no left/right chains", s.name);
    for (auto [a, b] : {std::pair{0, 1}, std::pair{3, 4}}) {
        const auto &ca = s.kinematic_chain[static_cast<size_t>(a)],
                   &cb = s.kinematic_chain[static_cast<size_t>(b)];
        PF_CHECK(ca.size() == cb.size(), "skeleton {}: chains {} and {} differ in length", s.name, a, b);
        // The chains share their first joint (root or spine), which stays.
        for (size_t i = 1; i < ca.size(); ++i) {
            map[static_cast<size_t>(ca[i])] = cb[i];
            map[static_cast<size_t>(cb[i])] = ca[i];
        }
    }
    return map;
}

JointPositions mirror_joints(const JointPositions& joints, const HmlSkeleton& s) {
    PF_CHECK(joints.n_joints == s.n_joints(), "{} joints for skeleton {}", joints.n_joints, s.name);
    const std::vector<int> map = mirror_joint_map(s);
    JointPositions out(joints.n_frames, joints.n_joints);
    for (int t = 0; t < joints.n_frames; ++t)
        for (int j = 0; j < joints.n_joints; ++j) {
            Vec3 p = joints.at(t, map[static_cast<size_t>(j)]);
            out.set(t, j, {-p.x, p.y, p.z});
        }
    return out;
}

FeatureFrames mirror_hml_features(const FeatureFrames& f, const HmlSkeleton& s) {
    const HmlLayout L(s.n_joints());
    PF_CHECK(f.dim == L.dim, "{} feature columns for skeleton {} ({})", f.dim, s.name, L.dim);
    const std::vector<int> map = mirror_joint_map(s);
    FeatureFrames out(f.n_frames, f.dim);
    for (int t = 0; t < f.n_frames; ++t) {
        const float* in                     = f.row(t);
        float* o                            = out.row(t);
        o[L.root_rot_velocity.begin]        = -in[L.root_rot_velocity.begin];
        o[L.root_linear_velocity.begin]     = -in[L.root_linear_velocity.begin];
        o[L.root_linear_velocity.begin + 1] = in[L.root_linear_velocity.begin + 1];
        o[L.root_y.begin]                   = in[L.root_y.begin];
        for (int j = 1; j < s.n_joints(); ++j) {
            const int m    = map[static_cast<size_t>(j)];
            const float* p = in + L.ric.begin + (m - 1) * 3;
            float* q       = o + L.ric.begin + (j - 1) * 3;
            q[0] = -p[0], q[1] = p[1], q[2] = p[2];
            // 6D = the first two columns of R; M R M negates y, z of column 0 and x of column 1.
            const float* r = in + L.rot6d.begin + (m - 1) * 6;
            float* w       = o + L.rot6d.begin + (j - 1) * 6;
            w[0] = r[0], w[1] = -r[1], w[2] = -r[2], w[3] = -r[3], w[4] = r[4], w[5] = r[5];
        }
        for (int j = 0; j < s.n_joints(); ++j) {
            const float* p = in + L.local_velocity.begin + map[static_cast<size_t>(j)] * 3;
            float* q       = o + L.local_velocity.begin + j * 3;
            q[0] = -p[0], q[1] = p[1], q[2] = p[2];
        }
        const int c = L.foot_contact.begin;
        o[c] = in[c + 2], o[c + 1] = in[c + 3], o[c + 2] = in[c], o[c + 3] = in[c + 1];
    }
    return out;
}

}  // namespace phasefusion::motion
