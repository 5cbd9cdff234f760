// The exported functions of libphasefusion (include/phasefusion.h): each checks its handles, runs
// the same pipeline the CLI and the server run, and turns exceptions into a status (c_api_status.h).
#include "phasefusion.h"

#include <cstring>
#include <filesystem>
#include <memory>
#include <type_traits>

#include "capi/c_api_request.h"
#include "capi/c_api_result.h"
#include "capi/c_api_status.h"
#include "capi/library_location.h"
#include "core/error.h"
#include "motion/hml_skeleton.h"
#include "serve/api_request.h"
#include "serve/work_budget.h"

extern const char* const kPhasefusionVersion;

namespace {
using namespace phasefusion;
using capi::guarded;

template <class T>
void expect_handle(const T* p, const char* what) {
    PF_EXPECT_INPUT(p != nullptr, (Where{"", 0, what}), "is NULL");
}

// A C caller may pass any integer as a pf_format (a newer header's value, a bad cast): it is read as
// its bytes, since loading an out-of-range value as the enum is already undefined in C++.
model::MotionFormat format_of(const pf_format& f) {
    std::underlying_type_t<pf_format> code = 0;
    static_assert(sizeof code == sizeof f);
    std::memcpy(&code, &f, sizeof code);
    switch (code) {
        case PF_FORMAT_JSON:
            return model::MotionFormat::Json;
        case PF_FORMAT_BVH:
            return model::MotionFormat::Bvh;
        case PF_FORMAT_NPY:
            return model::MotionFormat::Npy;
        case PF_FORMAT_GLB:
            return model::MotionFormat::Glb;
        default:
            break;
    }
    throw Error(ErrorKind::BadInput, Where{"", 0, "format"},
                fmt::format("{} is not a format this build writes (JSON 0, BVH 1, NPY 2, GLB 3)",
                            static_cast<long long>(code)));
}

model::GeneratedMotion run(const pf_model& m, const model::GenerateRequest& q) {
    PF_EXPECT_INPUT(m.generator.feature_dim() == motion::t2m_skeleton().feature_dim(),
                    (Where{m.path, 0, "pose_dim"}),
                    "{} features: the library writes the 22-joint skeleton only", m.generator.feature_dim());
    return m.generator.generate(q);
}

}  // namespace

extern "C" {

uint32_t pf_abi_version(void) {
    return PF_ABI_VERSION;
}
const char* pf_version(void) {
    return kPhasefusionVersion;
}
const char* pf_last_error(void) {
    return capi::last_error();
}

pf_status pf_options_init(pf_options* options, size_t size) {
    return guarded([&] { capi::init_options(options, size); });
}

pf_status pf_prompt_init(pf_prompt* prompt, size_t size) {
    return guarded([&] { capi::init_prompt(prompt, size); });
}

pf_status pf_model_load(const char* path, pf_model** out) {
    return guarded([&] {
        expect_handle(out, "out");
        *out = nullptr;
        const std::filesystem::path file =
            path && *path ? std::filesystem::path(path) : capi::default_model_file();
        PF_EXPECT_INPUT(std::filesystem::exists(file), (Where{file.string(), 0, ""}), "no model file here{}",
                        path && *path ? "" : " (the bundled default model; pass a path)");
        auto m    = std::make_unique<pf_model>(pf_model{model::TextToMotion::load(file), "", "", ""});
        m->path   = std::filesystem::absolute(file).lexically_normal().string();
        m->name   = m->generator.info().name;
        m->digest = m->generator.info().digest;
        *out      = m.release();
    });
}

void pf_model_free(pf_model* model) {
    delete model;
}
const char* pf_model_name(const pf_model* model) {
    return model ? model->name.c_str() : "";
}
const char* pf_model_digest(const pf_model* model) {
    return model ? model->digest.c_str() : "";
}
int32_t pf_model_feature_dim(const pf_model* model) {
    return model ? model->generator.feature_dim() : 0;
}

pf_status pf_generate(const pf_model* model, const pf_prompt* prompts, size_t n_prompts,
                      const pf_options* options, pf_result** out) {
    return guarded([&] {
        expect_handle(model, "model");
        expect_handle(out, "out");
        *out               = nullptr;
        const pf_options o = options ? capi::read_options(options) : pf_default_options();
        const model::GenerateRequest q =
            capi::request_of(prompts, n_prompts, o, model->generator.feature_dim());
        *out = capi::make_result(*model, run(*model, q), q, model::MotionFormat::Json);
    });
}

pf_status pf_generate_json(const pf_model* model, const char* request_json, pf_progress_fn progress,
                           void* progress_user_data, pf_result** out) {
    return guarded([&] {
        expect_handle(model, "model");
        expect_handle(out, "out");
        expect_handle(request_json, "request_json");
        *out = nullptr;
        // The server's own parser and limits, so that a body the server refuses is refused here.
        const serve::ServeLimits limits;
        const serve::GenerateCall call = serve::parse_generate_call(request_json, limits);
        model::GenerateRequest q       = model::request_from_timeline(call.timeline, call.settings);
        if (const auto over = serve::over_budget(serve::work_of(q), limits))
            throw Error(ErrorKind::BadInput, Where{"", 0, "body"}, *over);
        q.on_step = capi::progress_step(progress, progress_user_data);
        *out = capi::make_result(*model, run(*model, q), q, call.format.value_or(model::MotionFormat::Json));
    });
}

void pf_result_free(pf_result* result) {
    delete result;
}

int32_t pf_result_frames(const pf_result* r) {
    return r ? r->motion.joints.n_frames : 0;
}
int32_t pf_result_joint_count(const pf_result* r) {
    return r ? r->motion.joints.n_joints : 0;
}
double pf_result_fps(const pf_result* r) {
    return r ? r->motion.fps : 0;
}
const float* pf_result_joints(const pf_result* r) {
    return r ? r->joints.data() : nullptr;
}
const float* pf_result_root(const pf_result* r) {
    return r ? r->root.data() : nullptr;
}

const float* pf_result_local_rotations(const pf_result* r) {
    if (!r) return nullptr;
    auto* m = const_cast<pf_result*>(r);  // made once, then read-only
    if (guarded([&] { capi::ensure_rotations(*m); }) != PF_OK) return nullptr;
    return m->local_rotations->data();
}

const float* pf_result_rest_offsets(const pf_result* r) {
    if (!r) return nullptr;
    auto* m = const_cast<pf_result*>(r);
    if (guarded([&] { capi::ensure_rotations(*m); }) != PF_OK) return nullptr;
    return m->rest_offsets->data();
}

const int32_t* pf_result_parents(const pf_result* r) {
    return r ? r->parents.data() : nullptr;
}

const char* pf_result_joint_name(const pf_result* r, int32_t joint) {
    const auto& names = motion::t2m_skeleton().joint_names;
    if (!r || joint < 0 || joint >= static_cast<int32_t>(names.size())) return nullptr;
    return names[static_cast<size_t>(joint)].c_str();
}

const uint8_t* pf_result_contacts(const pf_result* r) {
    return r && !r->motion.contacts.empty() ? r->motion.contacts.data() : nullptr;
}

int32_t pf_result_segment_count(const pf_result* r) {
    return r ? static_cast<int32_t>(r->motion.segments.size()) : 0;
}

pf_status pf_result_segment(const pf_result* r, int32_t index, int32_t* start_frame, int32_t* end_frame,
                            const char** text) {
    return guarded([&] {
        expect_handle(r, "result");
        PF_EXPECT_INPUT(index >= 0 && index < static_cast<int32_t>(r->motion.segments.size()),
                        (Where{"", 0, "index"}), "is {}: the result has {} segment(s)", index,
                        r->motion.segments.size());
        const auto& s = r->motion.segments[static_cast<size_t>(index)];
        if (start_frame) *start_frame = s.start_frame;
        if (end_frame) *end_frame = s.end_frame;
        if (text) *text = r->segment_texts[static_cast<size_t>(index)].c_str();
    });
}

pf_status pf_result_file(pf_result* r, pf_format format, const char** data, size_t* size) {
    return guarded([&] {
        expect_handle(r, "result");
        expect_handle(data, "data");
        expect_handle(size, "size");
        const std::string& bytes = capi::result_file(*r, format_of(format));
        *data                    = bytes.data();
        *size                    = bytes.size();
    });
}

pf_status pf_result_file_default(pf_result* r, const char** data, size_t* size) {
    return guarded([&] {
        expect_handle(r, "result");
        expect_handle(data, "data");
        expect_handle(size, "size");
        const std::string& bytes = capi::result_file(*r, r->default_format);
        *data                    = bytes.data();
        *size                    = bytes.size();
    });
}

pf_status pf_result_side_file(pf_result* r, const char* output_name, const char** data, size_t* size) {
    return guarded([&] {
        expect_handle(r, "result");
        expect_handle(output_name, "output_name");
        expect_handle(data, "data");
        expect_handle(size, "size");
        const std::string& bytes = capi::result_side_file(*r, output_name);
        *data                    = bytes.data();
        *size                    = bytes.size();
    });
}

int32_t pf_result_notice_count(const pf_result* r) {
    return r ? static_cast<int32_t>(r->notices.size()) : 0;
}

const char* pf_result_notice(const pf_result* r, int32_t index) {
    if (!r || index < 0 || index >= static_cast<int32_t>(r->notices.size())) return nullptr;
    return r->notices[static_cast<size_t>(index)].c_str();
}

}  // extern "C"
