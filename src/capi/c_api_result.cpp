#include "capi/c_api_result.h"

#include <memory>

#include "io/gltf_writer.h"
#include "motion/hml_skeleton.h"

extern const char* const kPhasefusionVersion;

namespace phasefusion::capi {

pf_result* make_result(const pf_model& model, model::GeneratedMotion motion, model::GenerateRequest request,
                       model::MotionFormat default_format) {
    auto r             = std::make_unique<pf_result>();
    r->motion          = std::move(motion);
    r->request         = std::move(request);
    r->request.on_step = nullptr;  // the caller's callback may not outlive the call
    r->default_format  = default_format;

    model::ProvenanceSources sources;
    sources.model_file      = model.path;
    sources.program_version = kPhasefusionVersion;
    r->segments             = model::generated_segments_json(r->motion, r->request);
    r->provenance = model::generated_provenance_json(r->motion, r->request, model.generator.info(), sources);

    const auto& j = r->motion.joints;
    r->joints.assign(j.xyz.begin(), j.xyz.end());
    r->root.resize(static_cast<size_t>(j.n_frames) * 3);
    for (int t = 0; t < j.n_frames; ++t)
        for (int c = 0; c < 3; ++c)
            r->root[static_cast<size_t>(t) * 3 + c] =
                static_cast<float>(j.xyz[static_cast<size_t>(t) * j.n_joints * 3 + c]);
    for (const auto& s : r->motion.segments) r->segment_texts.push_back(s.text);
    r->notices     = model::request_notices(model.generator, r->request, model.path);
    const auto& sk = motion::t2m_skeleton();
    r->parents.assign(sk.parents.begin(), sk.parents.end());
    return r.release();
}

void ensure_rotations(pf_result& r) {
    std::lock_guard lock(r.lazy_mutex);
    if (r.local_rotations) return;
    // The skeleton the BVH and the .glb hold (the rigid fit's rest offsets and local rotations).
    const io::SkeletonAnimation a =
        io::animation_from_joints(r.motion.joints, motion::t2m_skeleton(), r.motion.fps);
    const std::vector<motion::Quat>& local = a.local;
    std::vector<float> q(local.size() * 4), rest(a.rest.size() * 3, 0.0f);
    for (size_t i = 0; i < local.size(); ++i) {
        q[i * 4 + 0] = static_cast<float>(local[i].w);
        q[i * 4 + 1] = static_cast<float>(local[i].x);
        q[i * 4 + 2] = static_cast<float>(local[i].y);
        q[i * 4 + 3] = static_cast<float>(local[i].z);
    }
    for (size_t k = 1; k < a.rest.size(); ++k) {
        rest[k * 3 + 0] = static_cast<float>(a.rest[k].x);
        rest[k * 3 + 1] = static_cast<float>(a.rest[k].y);
        rest[k * 3 + 2] = static_cast<float>(a.rest[k].z);
    }
    r.rest_offsets    = std::move(rest);
    r.local_rotations = std::move(q);
}

const std::string& result_file(pf_result& r, model::MotionFormat format) {
    std::lock_guard lock(r.lazy_mutex);
    auto& slot = r.files[static_cast<size_t>(format)];
    if (!slot) slot = model::format_generated_motion(format, r.motion, r.segments, r.provenance);
    return *slot;
}

const std::string& result_side_file(pf_result& r, const std::string& output_name) {
    std::lock_guard lock(r.lazy_mutex);
    r.side_file = model::format_side_json(r.segments, r.provenance, output_name);
    return r.side_file;
}

}  // namespace phasefusion::capi
