#include "motion/hml_features.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::motion {
namespace {

constexpr Vec3 kUp{0, 1, 0};
constexpr Vec3 kForward{0, 0, 1};

double abs_max(const Vec3& v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// Q1-Q3: re-lengthen every bone to the target, keeping its direction; scale the root trajectory
// by the leg-length ratio measured on frame 0 only.
JointPositions uniform_skeleton(const JointPositions& src, const HmlSkeleton& sk,
                                const std::vector<Vec3>& tgt, double& scale_rt) {
    const int J      = sk.n_joints();
    auto bone_length = [&](int j) { return norm(src.at(0, j) - src.at(0, sk.parents[j])); };
    double src_leg   = bone_length(sk.l_idx1) + bone_length(sk.l_idx2);
    double tgt_leg   = abs_max(tgt[sk.l_idx1]) + abs_max(tgt[sk.l_idx2]);
    PF_EXPECT_INPUT(src_leg > 0 && std::isfinite(src_leg), (Where{"", 0, "joints"}),
                    "the leg bones ({}-{}, {}-{}) have zero length at frame 0: not a skeleton",
                    sk.parents[sk.l_idx1], sk.l_idx1, sk.parents[sk.l_idx2], sk.l_idx2);
    scale_rt = tgt_leg / src_leg;

    JointPositions out(src.n_frames, J);
    for (int t = 0; t < src.n_frames; ++t) {
        out.set(t, 0, src.at(t, 0) * scale_rt);
        for (const auto& chain : sk.kinematic_chain) {
            for (size_t i = 1; i < chain.size(); ++i) {
                int a = chain[i - 1], b = chain[i];
                Vec3 bone     = src.at(t, b) - src.at(t, a);
                double length = norm(bone);
                PF_EXPECT_INPUT(length > 0 && std::isfinite(length), (Where{"", 0, "joints"}),
                                "frame {}: bone {} -> {} ({} -> {}) has zero or non-finite length", t, a, b,
                                sk.joint_names[a], sk.joint_names[b]);
                Vec3 dir = bone * (1.0 / length);
                out.set(t, b, out.at(t, a) + dir * norm(tgt[b]));
            }
        }
    }
    return out;
}

// Q9: scipy.ndimage.gaussian_filter1d(x, sigma=20, axis=0, mode='nearest'), truncate 4.0.
std::vector<Vec3> gaussian_smooth_nearest(const std::vector<Vec3>& x, double sigma) {
    const int radius = static_cast<int>(4.0 * sigma + 0.5);
    std::vector<double> w(2 * radius + 1);
    double sum = 0;
    for (int k = -radius; k <= radius; ++k) sum += w[k + radius] = std::exp(-0.5 * (k / sigma) * (k / sigma));
    for (double& v : w) v /= sum;
    const int n = static_cast<int>(x.size());
    std::vector<Vec3> out(n);
    for (int t = 0; t < n; ++t) {
        Vec3 acc;
        for (int k = -radius; k <= radius; ++k) acc += x[std::clamp(t + k, 0, n - 1)] * w[k + radius];
        out[t] = acc;
    }
    return out;
}

void write_vec(float* dst, const Vec3& v) {
    dst[0] = static_cast<float>(v.x);
    dst[1] = static_cast<float>(v.y);
    dst[2] = static_cast<float>(v.z);
}

}  // namespace

std::vector<Vec3> target_offsets_from_pose(const JointPositions& pose, int frame, const HmlSkeleton& sk) {
    std::vector<Vec3> out(sk.n_joints());
    for (int j = 1; j < sk.n_joints(); ++j)
        out[j] = sk.raw_offsets[j] * norm(pose.at(frame, j) - pose.at(frame, sk.parents[j]));
    return out;
}

HmlFeatureResult extract_hml_features(const JointPositions& joints, const HmlSkeleton& sk,
                                      const std::vector<Vec3>& target_offsets) {
    const int J = sk.n_joints();
    const int T = joints.n_frames;
    PF_EXPECT_INPUT(joints.n_joints == J, (Where{"", 0, "joints"}),
                    "the {} skeleton has {} joints, the input has {}", sk.name, J, joints.n_joints);
    PF_EXPECT_INPUT(T >= 2, (Where{"", 0, "joints"}), "need at least 2 frames, got {}", T);
    for (double v : joints.xyz)
        PF_EXPECT_INPUT(std::isfinite(v), (Where{"", 0, "joints"}), "non-finite joint position");
    const std::vector<Vec3>& tgt = target_offsets.empty() ? sk.target_offsets : target_offsets;
    PF_CHECK(static_cast<int>(tgt.size()) == J, "target offsets for {} joints, skeleton has {}", tgt.size(),
             J);
    for (int j = 1; j < J; ++j)
        PF_EXPECT_INPUT(norm(tgt[j]) > 0 && std::isfinite(norm(tgt[j])), (Where{"", 0, "target offsets"}),
                        "joint {} ({}) has a zero or non-finite target offset", j, sk.joint_names[j]);

    HmlFeatureResult result;
    result.uniform = uniform_skeleton(joints, sk, tgt, result.scale_rt);

    // Q4-Q6: floor over all frames and joints, xz origin at frame 0's root, face +Z at frame 0.
    JointPositions g = result.uniform;
    double floor     = std::numeric_limits<double>::infinity();
    for (size_t i = 1; i < g.xyz.size(); i += 3) floor = std::min(floor, g.xyz[i]);
    result.floor_height = floor;
    const Vec3 origin{g.at(0, 0).x, floor, g.at(0, 0).z};
    auto [r_hip, l_hip, sdr_r, sdr_l] = sk.face_joint_indx;
    Vec3 across0 = normalize((g.at(0, r_hip) - g.at(0, l_hip)) + (g.at(0, sdr_r) - g.at(0, sdr_l)));
    Quat q0      = qbetween(normalize(cross(kUp, across0)), kForward);
    for (int t = 0; t < T; ++t)
        for (int j = 0; j < J; ++j) g.set(t, j, qrot(q0, g.at(t, j) - origin));
    result.global = g;

    // Q8-Q10: per-frame heading from the *swapped* hip pair, smoothed unnormalised, r[0] = identity.
    std::vector<Vec3> forward(T);
    for (int t = 0; t < T; ++t) {
        Vec3 across = normalize((g.at(t, r_hip) - g.at(t, l_hip)) * -1.0 + (g.at(t, sdr_r) - g.at(t, sdr_l)));
        forward[t]  = cross(kUp, across);
    }
    forward = gaussian_smooth_nearest(forward, 20.0);
    std::vector<Quat> r(T);
    for (int t = 0; t < T; ++t) r[t] = qbetween(normalize(forward[t]), kForward);
    r[0] = Quat{1, 0, 0, 0};

    // E, Q11: local rotations; every chain starts from the root rotation.
    std::vector<Quat> local(static_cast<size_t>(T) * J);
    for (int t = 0; t < T; ++t) {
        local[static_cast<size_t>(t) * J] = r[t];
        for (const auto& chain : sk.kinematic_chain) {
            Quat R = r[t];
            for (size_t i = 0; i + 1 < chain.size(); ++i) {
                int a = chain[i], b = chain[i + 1];
                Quat g_ab = qbetween(sk.raw_offsets[b], normalize(g.at(t, b) - g.at(t, a)));
                Quat loc  = qmul(qconj(R), g_ab);
                local[static_cast<size_t>(t) * J + b] = loc;
                R                                     = qmul(R, loc);
            }
        }
    }

    // F: assembly, T-1 rows.
    HmlLayout layout(J);
    FeatureFrames& f = result.features = FeatureFrames(T - 1, layout.dim);
    for (int t = 0; t + 1 < T; ++t) {
        float* row = f.row(t);
        Quat rv    = qmul(r[t + 1], qconj(r[t]));
        row[layout.root_rot_velocity.begin] =
            static_cast<float>(std::asin(std::clamp(rv.y, -1.0, 1.0)));                            // Q13, Q14
        Vec3 lin                                   = qrot(r[t + 1], g.at(t + 1, 0) - g.at(t, 0));  // Q16
        row[layout.root_linear_velocity.begin]     = static_cast<float>(lin.x);
        row[layout.root_linear_velocity.begin + 1] = static_cast<float>(lin.z);
        Vec3 root                                  = g.at(t, 0);
        row[layout.root_y.begin]                   = static_cast<float>(root.y);
        const Vec3 root_xz{root.x, 0, root.z};
        for (int j = 1; j < J; ++j) {
            write_vec(row + layout.ric.begin + (j - 1) * 3, qrot(r[t], g.at(t, j) - root_xz));  // Q18
            Mat3 m    = quat_to_matrix(local[static_cast<size_t>(t) * J + j]);                  // Q12
            float* r6 = row + layout.rot6d.begin + (j - 1) * 6;
            for (int k = 0; k < 3; ++k) {
                r6[k]     = static_cast<float>(m[k][0]);
                r6[3 + k] = static_cast<float>(m[k][1]);
            }
        }
        for (int j = 0; j < J; ++j)
            write_vec(row + layout.local_velocity.begin + j * 3,
                      qrot(r[t], g.at(t + 1, j) - g.at(t, j)));  // Q17
        const int feet[4] = {sk.fid_l[0], sk.fid_l[1], sk.fid_r[0], sk.fid_r[1]};
        for (int k = 0; k < 4; ++k) {
            Vec3 d                             = g.at(t + 1, feet[k]) - g.at(t, feet[k]);
            row[layout.foot_contact.begin + k] = dot(d, d) < sk.feet_thre ? 1.f : 0.f;  // Q7
        }
    }
    for (size_t i = 0; i < f.values.size(); ++i)
        PF_EXPECT_INPUT(std::isfinite(f.values[i]), (Where{"", 0, "joints"}),
                        "features are not finite ({}, frame {}): are the positions in range and the skeleton "
                        "well formed?",
                        layout.describe_column(static_cast<int>(i % layout.dim)), i / layout.dim);
    return result;
}

}  // namespace phasefusion::motion
