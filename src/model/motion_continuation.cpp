#include "model/motion_continuation.h"

#include <cmath>

#include "compose/frame_clock.h"
#include "compose/root_motion.h"
#include "core/error.h"

namespace phasefusion::model {

ContinuationPoint continuation_point(const GeneratedMotion& m, int frame, double tempo) {
    PF_CHECK(frame >= 0 && frame < m.features.n_frames && frame < m.joints.n_frames, "frame {} of {}", frame,
             m.joints.n_frames);
    ContinuationPoint p;
    motion::FeatureFrames one(1, m.features.dim);
    std::copy(m.features.row(frame), m.features.row(frame) + m.features.dim, one.row(0));
    compose::scale_frame_increments(one, 1.0 / compose::FrameClock{m.fps, tempo, 20.0}.step());
    p.features = one.values;
    p.joints   = motion::JointPositions(1, m.joints.n_joints);
    for (int j = 0; j < m.joints.n_joints; ++j) p.joints.set(0, j, m.joints.at(frame, j));
    return p;
}

GeneratedMotion continue_motion(const TextToMotion& model, const ContinuationPoint& from,
                                const PromptSegment& next, const GenerateRequest& options) {
    GenerateRequest q = options;
    q.segments        = {next};
    q.segments[0].n_frames += 1;  // frame 0 is `from` again
    q.loop = q.in_place   = false;
    q.start_pose          = from.features;
    q.start_pose_guidance = q.pose_guidance;  // the --then join's weight, not a user's start pose's
    q.cleanup             = false;            // after the motion is placed and eased onto `from`
    GeneratedMotion m     = model.generate(q);
    compose::continue_from(m.joints, from.joints, 0);
    // The sampled frame 0 is near `from`'s pose, not on it (the pose guides the sampling, it does
    // not fix it): the difference is eased out over the --then join window (raised cosine), so the
    // first frame kept is about one frame's motion from `from`. Measured on a 10-minute stream
    // (docs/serve.md): without it a new prompt's first frame jumped 3.4x a frame's usual motion.
    const double step = compose::FrameClock{q.fps, q.tempo, 20.0}.step();
    const int window  = std::max(1, static_cast<int>(std::lround(kDefaultBlendFrames / step)));
    const int J0      = m.joints.n_joints;
    std::vector<motion::Vec3> delta(J0);
    for (int j = 0; j < J0; ++j) delta[j] = from.joints.at(0, j) - m.joints.at(0, j);
    for (int t = 0; t < std::min(window, m.joints.n_frames); ++t) {
        const double w = 0.5 * (1 + std::cos(3.14159265358979323846 * t / window));
        for (int j = 0; j < J0; ++j) m.joints.set(t, j, m.joints.at(t, j) + delta[j] * w);
    }
    if (options.cleanup) clean_generated_motion(m, q);
    const int n = m.joints.n_frames - 1, J = m.joints.n_joints, D = m.features.dim;
    for (motion::JointPositions* joints : {&m.joints, &m.raw_joints}) {
        if (joints->n_frames != n + 1) continue;
        joints->xyz.erase(joints->xyz.begin(), joints->xyz.begin() + static_cast<long>(J) * 3);
        joints->n_frames = n;
    }
    if (!m.contacts.empty()) m.contacts.erase(m.contacts.begin(), m.contacts.begin() + 4);
    m.features.values.erase(m.features.values.begin(), m.features.values.begin() + D);
    m.features.n_frames = n;
    for (auto& s : m.segments) {
        s.start_frame = std::max(0, s.start_frame - 1);
        s.end_frame   = std::max(0, s.end_frame - 1);
    }
    return m;
}

}  // namespace phasefusion::model
