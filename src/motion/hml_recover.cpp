#include "motion/hml_recover.h"

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::motion {

JointPositions recover_from_ric(const FeatureFrames& features, int n_joints) {
    HmlLayout layout(n_joints);
    PF_CHECK(features.dim == layout.dim, "features have {} columns, a {}-joint skeleton needs {}",
             features.dim, n_joints, layout.dim);
    const int T = features.n_frames;
    JointPositions out(T, n_joints);
    double angle = 0.0;
    Vec3 root{0, 0, 0};
    for (int t = 0; t < T; ++t) {
        const float* f = features.row(t);
        if (t > 0) angle += features.row(t - 1)[layout.root_rot_velocity.begin];
        Quat q_inv = qconj(Quat{std::cos(angle), 0, std::sin(angle), 0});
        if (t > 0) {
            const float* prev = features.row(t - 1);
            Vec3 vel{prev[layout.root_linear_velocity.begin], 0.0,
                     prev[layout.root_linear_velocity.begin + 1]};
            root += qrot(q_inv, vel);
        }
        root.y = f[layout.root_y.begin];
        out.set(t, 0, root);
        for (int j = 1; j < n_joints; ++j) {
            const float* r = f + layout.ric.begin + (j - 1) * 3;
            Vec3 p         = qrot(q_inv, Vec3{r[0], r[1], r[2]});
            out.set(t, j, {p.x + root.x, p.y, p.z + root.z});
        }
    }
    return out;
}

}  // namespace phasefusion::motion
