#include "capi/c_api_request.h"

#include <cmath>
#include <cstring>
#include <string>

#include "compose/timeline.h"
#include "core/error.h"

namespace phasefusion::capi {
namespace {

constexpr int kMaxSteps = 1000;  // the CLI's --steps range

template <class T>
void init_prefix(T* out, size_t size, const T& defaults) {
    std::memcpy(out, &defaults, std::min(size, sizeof(T)));
}

template <class T>
T read_versioned(const T* in, const T& defaults, const std::string& what) {
    PF_EXPECT_INPUT(in != nullptr, (Where{"", 0, what}), "is NULL");
    const size_t size = in->struct_size;
    PF_EXPECT_INPUT(size >= sizeof(size_t) && size <= sizeof(T), (Where{"", 0, what + ".struct_size"}),
                    "is {}; this library reads {} to {} bytes (set it with the header's "
                    "pf_default_*() or the *_init function)",
                    size, sizeof(size_t), sizeof(T));
    T out = defaults;
    std::memcpy(&out, in, size);
    out.struct_size = sizeof(T);
    return out;
}

pf_options default_options() {
    pf_options o{};
    o.struct_size    = sizeof(pf_options);
    o.fps            = model::kDefaultFps;
    o.tempo          = model::kDefaultTempo;
    o.seed           = model::kDefaultSeed;
    o.guidance       = model::kDefaultGuidance;
    o.steps          = model::kDefaultSteps;
    o.blend_frames   = -1;
    o.cleanup        = 1;
    o.start_pose_dim = 0;
    return o;
}

pf_prompt default_prompt() {
    pf_prompt p{};
    p.struct_size  = sizeof(pf_prompt);
    p.guidance     = -1;
    p.blend_frames = -1;
    p.mix_weight   = 0.5;
    return p;
}

compose::TimelineSegment segment_of(const pf_prompt& p, size_t index) {
    const std::string field = "prompts[" + std::to_string(index) + "]";
    PF_EXPECT_INPUT(p.text != nullptr, (Where{"", 0, field + ".text"}), "is NULL");
    compose::TimelineSegment s;
    s.text = p.text;
    // Any value but 0 (unset) reaches validate_timeline, which names what is wrong with it.
    if (p.frames != 0)
        s.frames = p.frames;
    else if (p.seconds != 0)
        s.seconds = p.seconds;
    else
        s.seconds = model::kDefaultSegmentSeconds;  // what the CLI and the server give a prompt
    if (p.has_seed) s.seed = p.seed;
    if (p.guidance >= 0 || std::isnan(p.guidance)) s.guidance = p.guidance;
    if (p.blend_frames >= 0) s.blend_frames = p.blend_frames;
    if (p.mix_text) s.mix = compose::MixSpec{p.mix_text, p.mix_weight};
    return s;
}

// The timeline's field names in the C API's terms: "segments[2].seconds" is "prompts[2].seconds",
// a request-wide "fps" is "options.fps".
std::string c_field_name(const std::string& timeline_field) {
    const std::string segments = "segments";
    if (timeline_field.rfind(segments, 0) == 0) return "prompts" + timeline_field.substr(segments.size());
    return timeline_field.empty() ? timeline_field : "options." + timeline_field;
}

}  // namespace

std::function<void(int, int)> progress_step(pf_progress_fn progress, void* user_data) {
    if (!progress) return {};
    return [progress, user_data](int done, int total) {
        if (progress(user_data, done, total) != 0)
            throw Error(ErrorKind::Cancelled, {}, "the progress callback cancelled the generation");
    };
}

void init_options(pf_options* options, size_t size) {
    PF_EXPECT_INPUT(options != nullptr, (Where{"", 0, "options"}), "is NULL");
    pf_options d  = default_options();
    d.struct_size = std::min(size, sizeof(pf_options));
    init_prefix(options, size, d);
}

void init_prompt(pf_prompt* prompt, size_t size) {
    PF_EXPECT_INPUT(prompt != nullptr, (Where{"", 0, "prompt"}), "is NULL");
    pf_prompt d   = default_prompt();
    d.struct_size = std::min(size, sizeof(pf_prompt));
    init_prefix(prompt, size, d);
}

pf_options read_options(const pf_options* options) {
    return read_versioned(options, default_options(), "options");
}

pf_prompt read_prompt(const pf_prompt* prompt, size_t index) {
    return read_versioned(prompt, default_prompt(), "prompts[" + std::to_string(index) + "]");
}

model::GenerateRequest request_of(const pf_prompt* prompts, size_t n_prompts, const pf_options& o,
                                  int feature_dim) {
    PF_EXPECT_INPUT(prompts != nullptr && n_prompts > 0, (Where{"", 0, "prompts"}),
                    "none given: at least one prompt");
    PF_EXPECT_INPUT(n_prompts <= static_cast<size_t>(compose::kTimelineMaxSegments),
                    (Where{"", 0, "prompts"}), "{} given: at most {}", n_prompts,
                    compose::kTimelineMaxSegments);
    compose::Timeline tl;
    for (size_t k = 0; k < n_prompts; ++k) tl.segments.push_back(segment_of(read_prompt(&prompts[k], k), k));
    // The request-wide values go through the timeline too, so that they meet the ranges a timeline
    // file and the CLI's flags meet.
    tl.fps      = o.fps;
    tl.tempo    = o.tempo;
    tl.seed     = o.seed;
    tl.guidance = o.guidance;
    if (o.blend_frames >= 0) tl.blend_frames = o.blend_frames;
    tl.loop     = o.loop != 0;
    tl.in_place = o.in_place != 0;
    tl.cleanup  = o.cleanup != 0;
    try {
        validate_timeline(tl, "");
    } catch (const Error& e) {
        throw Error(e.kind(), Where{"", 0, c_field_name(e.where().field)}, e.message());
    }
    PF_EXPECT_INPUT(o.steps >= 1 && o.steps <= kMaxSteps, (Where{"", 0, "options.steps"}), "is {}: 1 to {}",
                    o.steps, kMaxSteps);
    PF_EXPECT_INPUT(o.threads >= 0, (Where{"", 0, "options.threads"}), "is {}: 0 (all cores) or more",
                    o.threads);

    model::GenerateSettings s;
    s.fps                    = o.fps;
    s.tempo                  = o.tempo;
    s.seed                   = o.seed;
    s.guidance               = o.guidance;
    s.blend_frames           = o.blend_frames < 0 ? -1 : o.blend_frames;
    s.loop                   = tl.loop;
    s.in_place               = tl.in_place;
    s.cleanup                = tl.cleanup;
    s.steps                  = o.steps;
    s.threads                = o.threads;
    model::GenerateRequest q = model::request_from_timeline(tl, s);
    if (o.start_pose) {
        PF_EXPECT_INPUT(o.start_pose_dim == feature_dim, (Where{"", 0, "options.start_pose_dim"}),
                        "is {}: the model's feature frame has {} values", o.start_pose_dim, feature_dim);
        q.start_pose.assign(o.start_pose, o.start_pose + feature_dim);
        for (size_t i = 0; i < q.start_pose.size(); ++i)
            PF_EXPECT_INPUT(std::isfinite(q.start_pose[i]), (Where{"", 0, "options.start_pose"}),
                            "value {} is not finite", i);
    }
    q.on_step = progress_step(o.progress, o.progress_user_data);
    return q;
}

}  // namespace phasefusion::capi
