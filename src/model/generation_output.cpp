#include "model/generation_output.h"

#include <fmt/format.h>

#include <algorithm>

#include "io/bvh_writer.h"
#include "io/gltf_writer.h"
#include "io/joints_to_bvh.h"
#include "io/motion_json.h"
#include "io/npy.h"
#include "motion/hml_skeleton.h"

namespace phasefusion::model {
using nlohmann::json;

json generated_segments_json(const GeneratedMotion& m, const GenerateRequest& q) {
    json segs = json::array();
    for (size_t k = 0; k < m.segments.size(); ++k) {
        const auto& g = m.segments[k];
        json timing   = {
              {"predicted",
               {{"period", g.predicted.period},
                {"lead_in", g.predicted.lead_in},
                {"lead_out", g.predicted.lead_out}}},
              {"used",
               {{"ts", g.grid.ts}, {"te", g.grid.te}, {"cycles", g.grid.n_cycles}, {"period", g.grid.period}}}};
        json seg = {
            {"text", g.text}, {"start_frame", g.start_frame}, {"end_frame", g.end_frame}, {"timing", timing}};
        if (k > 0) seg["blend_frames"] = g.blend_frames;
        if (k < q.segments.size() && !q.segments[k].mix_text.empty())
            seg["mix"] = {{"text", q.segments[k].mix_text}, {"weight", q.segments[k].mix_weight}};
        segs.push_back(seg);
    }
    return segs;
}

json generated_provenance_json(const GeneratedMotion& m, const GenerateRequest& q, const ModelInfo& info,
                               const ProvenanceSources& src) {
    json segs = generated_segments_json(m, q), req_segs = json::array();
    for (size_t k = 0; k < m.segments.size() && k < q.segments.size(); ++k) {
        const auto& p = q.segments[k];
        json rs = {{"text", p.text}, {"frames", p.n_frames}, {"seed", p.seed}, {"guidance", p.guidance}};
        if (!p.mix_text.empty()) rs["mix"] = {{"text", p.mix_text}, {"weight", p.mix_weight}};
        req_segs.push_back(rs);
    }
    const int frames  = m.joints.n_frames;
    const auto& first = q.segments.front();
    // Steps per sampling, what a replay passes back: DDPM always runs all of its schedule.
    const int steps = q.ddpm ? m.n_denoiser_calls / std::max(1, q.n_samplings()) : q.steps;
    json request    = {{"text", first.text},
                       {"frames", frames},
                       {"seconds", frames / q.fps},
                       {"fps", q.fps},
                       {"tempo", q.tempo},
                       {"seed", first.seed},
                       {"sampler", q.ddpm ? "ddpm" : "ddim"},
                       {"steps", steps},
                       {"guidance", first.guidance},
                       {"eta", q.eta},
                       {"period_override", q.period},
                       {"segments", req_segs},
                       {"loop", q.loop},
                       {"in_place", q.in_place},
                       {"join_pose", q.join_pose},
                       {"pose_guidance", q.pose_guidance},
                       {"start_pose", src.start_pose},
                       {"start_frame", src.start_frame},
                       {"timeline", src.timeline}};
    if (q.loop) request["loop_cycles"] = m.loop_cycles;
    if (q.path) {
        json points = json::array();
        for (const auto& p : q.path->points) points.push_back({p[0], p[1]});
        request["path"] = {{"points", points}};
        if (!q.path->times.empty()) request["path"]["times"] = q.path->times;
    }
    if (q.arrive) {
        request["arrive"] = {{"x", q.arrive->x}, {"z", q.arrive->z}};
        if (q.arrive->heading) request["arrive"]["heading"] = *q.arrive->heading;
    }
    if (!q.keyframes.empty()) {
        json key_frames = json::array();
        for (const auto& k : q.keyframes) key_frames.push_back(k.frame);
        request["keyframes"] = key_frames;
    }
    if (m.path)
        request["path_following"] = {{"length_m", m.path->length_m},
                                     {"own_travel_m", m.path->own_travel_m},
                                     {"tempo", m.path->tempo},
                                     {"passes", m.path->passes}};
    // Only when on, so that --no-cleanup writes what earlier builds wrote.
    if (!m.contacts.empty()) request["cleanup"] = true;
    return {{"request", request},
            {"model",
             {{"name", info.name},
              {"sha256", info.digest},
              {"licence", info.licence},
              {"file", std::filesystem::absolute(src.model_file).lexically_normal().string()}}},
            {"program", {{"name", "phasefusion"}, {"version", src.program_version}}},
            {"timing", segs.front()["timing"]}};
}

std::string format_generated_motion(MotionFormat format, const GeneratedMotion& m, const json& segments,
                                    const json& provenance) {
    const auto& sk = motion::t2m_skeleton();
    switch (format) {
        case MotionFormat::Bvh: {
            io::JointsToBVHOptions bo;
            bo.fps = m.fps;
            return io::format_bvh(io::joints_to_bvh(m.joints, sk, bo));
        }
        case MotionFormat::Npy:
            return io::format_npy_f32(
                {static_cast<size_t>(m.features.n_frames), static_cast<size_t>(m.features.dim)},
                std::span<const float>(m.features.values));
        case MotionFormat::Glb: {
            json extras        = provenance;
            extras["segments"] = segments;
            return io::format_glb(io::animation_from_joints(m.joints, sk, m.fps), extras.dump(),
                                  "phasefusion " + provenance["program"]["version"].get<std::string>());
        }
        case MotionFormat::Json:
            break;
    }
    return io::format_motion_json(m.joints, sk, m.fps, segments.dump(), provenance.dump(),
                                  m.contacts.empty() ? nullptr : &m.contacts);
}

std::vector<std::string> request_notices(const TextToMotion& gen, const GenerateRequest& q,
                                         const std::string& model_file) {
    std::vector<std::string> notices;
    for (const auto& seg : q.segments)
        for (const std::string* text : {&seg.text, &seg.mix_text}) {
            if (text->empty()) continue;
            const std::vector<std::string> unknown = gen.unknown_words(*text);
            if (unknown.empty()) continue;
            std::string words;
            for (const auto& w : unknown) words += (words.empty() ? "" : ", ") + w;
            notices.push_back(fmt::format(
                "the model does not know: {} (read as <unk>; 'phasefusion info {}' lists its vocabulary)",
                words, model_file));
        }
    return notices;
}

std::string format_side_json(const json& segments, const json& provenance, const std::string& output_name) {
    json side        = provenance;
    side["segments"] = segments;
    side["output"]   = output_name;
    return side.dump(1) + "\n";
}

}  // namespace phasefusion::model
