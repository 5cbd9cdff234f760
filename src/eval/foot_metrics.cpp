#include "eval/foot_metrics.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::eval {
namespace {

// The contact channels' joints in their order: the skeleton's fid_l then fid_r (ankle, toe).
const int kFootJoints[4] = {motion::t2m_skeleton().fid_l[0], motion::t2m_skeleton().fid_l[1],
                            motion::t2m_skeleton().fid_r[0], motion::t2m_skeleton().fid_r[1]};

void check_smpl(const motion::JointPositions& joints) {
    PF_EXPECT_INPUT(joints.n_joints == 22 && joints.n_frames >= 1, (Where{"", 0, "joints"}),
                    "needs SMPL-22 joints, got {} frames of {} joints", joints.n_frames, joints.n_joints);
}

double lowest_foot(const motion::JointPositions& joints, int t) {
    double y = joints.at(t, kFootJoints[0]).y;
    for (int j : kFootJoints) y = std::min(y, joints.at(t, j).y);
    return y;
}

}  // namespace

double contact_foot_speed(const motion::JointPositions& joints, const std::vector<uint8_t>& contacts,
                          double fps) {
    check_smpl(joints);
    PF_EXPECT_INPUT(contacts.size() == static_cast<size_t>(joints.n_frames) * 4, (Where{"", 0, "contacts"}),
                    "{} contact values for {} frames", contacts.size(), joints.n_frames);
    auto on  = [&](int t, int c) { return contacts[static_cast<size_t>(t) * 4 + c] != 0; };
    double s = 0;
    int n    = 0;
    for (int t = 1; t < joints.n_frames; ++t)
        for (int c = 0; c < 4; ++c) {
            if (!on(t, c) || !on(t - 1, c)) continue;
            const motion::Vec3 d = joints.at(t, kFootJoints[c]) - joints.at(t - 1, kFootJoints[c]);
            s += std::hypot(d.x, d.z) * fps;
            ++n;
        }
    return n ? s / n : 0.0;
}

double bone_length_spread(const motion::JointPositions& joints, const std::vector<int>& parents) {
    PF_EXPECT_INPUT(static_cast<int>(parents.size()) == joints.n_joints && joints.n_frames >= 1,
                    (Where{"", 0, "joints"}), "{} parents for {} joints", parents.size(), joints.n_joints);
    double worst = 0;
    for (int j = 1; j < joints.n_joints; ++j) {
        double lo = INFINITY, hi = 0;
        for (int t = 0; t < joints.n_frames; ++t) {
            const double l = motion::norm(joints.at(t, j) - joints.at(t, parents[j]));
            lo = std::min(lo, l), hi = std::max(hi, l);
        }
        worst = std::max(worst, hi - lo);
    }
    return worst;
}

double below_floor(const motion::JointPositions& joints) {
    check_smpl(joints);
    double s = 0;
    for (int t = 0; t < joints.n_frames; ++t) s += std::max(0.0, -lowest_foot(joints, t));
    return s / joints.n_frames;
}

double median_lowest_foot(const motion::JointPositions& joints) {
    check_smpl(joints);
    std::vector<double> low(joints.n_frames);
    for (int t = 0; t < joints.n_frames; ++t) low[t] = lowest_foot(joints, t);
    std::nth_element(low.begin(), low.begin() + low.size() / 2, low.end());
    return low[low.size() / 2];
}

}  // namespace phasefusion::eval
