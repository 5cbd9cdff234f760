#include "compose/root_motion.h"

#include <cmath>

#include "core/error.h"
#include "motion/facing.h"
#include "motion/hml_layout.h"

namespace phasefusion::compose {
namespace {

int joints_of(const motion::FeatureFrames& f) {
    for (int j : {22, 21})
        if (motion::HmlLayout(j).dim == f.dim) return j;
    PF_FAIL_INPUT((Where{"", 0, "features"}), "{} columns: not HumanML3D features of 22 or 21 joints", f.dim);
}

}  // namespace

void scale_frame_increments(motion::FeatureFrames& f, double step) {
    if (step == 1.0) return;
    const motion::HmlLayout L(joints_of(f));
    const float s = static_cast<float>(step);
    for (int t = 0; t < f.n_frames; ++t) {
        float* r = f.row(t);
        for (const auto& slice : {L.root_rot_velocity, L.root_linear_velocity, L.local_velocity})
            for (int c = slice.begin; c < slice.end(); ++c) r[c] *= s;
    }
}

void fix_loop_root(motion::FeatureFrames& f, int n_cycle, bool in_place) {
    PF_CHECK(n_cycle >= 1 && n_cycle <= f.n_frames, "loop of {} frames in {}", n_cycle, f.n_frames);
    const motion::HmlLayout L(joints_of(f));
    const int yaw = L.root_rot_velocity.begin, vx = L.root_linear_velocity.begin;
    double mean = 0;
    for (int t = 0; t < n_cycle; ++t) mean += f.row(t)[yaw];
    mean /= n_cycle;
    for (int t = 0; t < f.n_frames; ++t) {
        float* r = f.row(t);
        if (in_place) {
            r[yaw] = r[vx] = r[vx + 1] = 0.f;
        } else {
            r[yaw] = static_cast<float>(r[yaw] - mean);
        }
    }
}

void continue_from(motion::JointPositions& g, const motion::JointPositions& source, int frame) {
    PF_CHECK(g.n_frames >= 1 && g.n_joints == 22 && source.n_joints == 22,
             "continue_from needs 22-joint motion");
    PF_EXPECT_INPUT(frame >= 0 && frame < source.n_frames, (Where{"", 0, "--start-frame"}),
                    "must be in [0, {}], got {}", source.n_frames - 1, frame);
    const std::vector<double> one(source.xyz.begin() + static_cast<long>(frame) * 66,
                                  source.xyz.begin() + static_cast<long>(frame + 1) * 66);
    const double theta = motion::facing_angles(one, 1, 22)[0] - motion::facing_angles(g.xyz, 1, 22)[0];
    const double c = std::cos(theta), s = std::sin(theta);
    const motion::Vec3 from = g.at(0, 0), to = source.at(frame, 0);
    for (int t = 0; t < g.n_frames; ++t)
        for (int j = 0; j < g.n_joints; ++j) {
            const motion::Vec3 p = g.at(t, j);
            const double x = p.x - from.x, z = p.z - from.z;
            g.set(t, j, {to.x + x * c + z * s, p.y, to.z - x * s + z * c});
        }
}

}  // namespace phasefusion::compose
