#include "model/sample_motion.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/runtime.h"
#include "io/bundle_file.h"
#include "model/infer_backend.h"

namespace phasefusion::model {

namespace fs = std::filesystem;

namespace {

// The diffusion model's document: diffusion.pfb's own in a folder, the "diffusion" part of a
// packed model file.
nlohmann::json diffusion_document(const fs::path& model) {
    const fs::path path = fs::is_directory(model) ? model / "diffusion.pfb" : model;
    PF_EXPECT_INPUT(fs::exists(path), (Where{path.string(), 0, ""}),
                    "no diffusion model here; run 'phasefusion train-diffusion' first");
    auto j = nlohmann::json::parse(io::BundleReader::open(path).json(), nullptr, false);
    if (j.is_object() && !fs::is_directory(model) && j.contains("diffusion")) j = j["diffusion"];
    PF_EXPECT_INPUT(j.is_object() && j.contains("pose_dim") && j["pose_dim"].is_number_integer(),
                    (Where{path.string(), 0, "pose_dim"}), "not a diffusion model file");
    return j;
}

}  // namespace

int model_pose_dim(const fs::path& model_dir) {
    return diffusion_document(model_dir)["pose_dim"].get<int>();
}

std::string model_text_encoder(const fs::path& model_dir) {
    const auto j = diffusion_document(model_dir);
    if (!j.contains("config") || !j["config"].is_object()) return "builtin";
    return j["config"].value("text_encoder", "builtin");
}

SampleMotionResult sample_motion(const fs::path& model_dir, const SampleMotionRequest& q) {
    PF_EXPECT_INPUT(q.n_frames >= 1 && q.n_frames <= 100000, (Where{"", 0, "--frames"}),
                    "frames must be in [1, 100000], got {}", q.n_frames);
    const auto backend = InferBackend::load(model_dir);
    backend->set_threads(q.threads > 0 ? q.threads : runtime_threads());
    const infer::InferModel& m = backend->model();
    const int N                = m.config().diffusion_steps;
    PF_EXPECT_INPUT(q.ddpm || q.steps <= N, (Where{"", 0, "--steps"}), "at most {} DDIM steps for this model",
                    N);
    SampleMotionResult out;
    out.n_calls = q.ddpm ? N : q.steps;
    // The period the torch path's MotionGenerator uses: the request's, else the model's, else 40
    // frames (models that predate the field).
    out.period_frames = q.period_frames > 0     ? q.period_frames
                        : m.period_frames() > 0 ? m.period_frames()
                                                : 40.0;
    PF_EXPECT_INPUT(out.period_frames >= 1 && out.period_frames <= 100000, (Where{"", 0, "--period"}),
                    "period must be in [1, 100000] frames, got {}", out.period_frames);

    infer::SamplingOptions o;
    o.ddpm     = q.ddpm;
    o.steps    = q.steps;
    o.eta      = q.eta;
    o.seed     = q.seed;
    o.guidance = q.guidance;
    int done   = 0;
    if (q.on_step) o.on_step = [&] { q.on_step(++done, out.n_calls); };
    const std::vector<float> X = backend->sample_phase_params(q.text, q.start_pose, o);

    // One period looped over the whole clip: k = t / period, every frame periodic (as
    // PhaseCodec::looped_time), in float as the torch path divides.
    const int T = q.n_frames;
    std::vector<float> k(T);
    const float period = static_cast<float>(out.period_frames);
    for (int t = 0; t < T; ++t) k[t] = static_cast<float>(t) / period;
    const std::vector<uint8_t> periodic(T, 1);
    const std::vector<float> features = backend->decode_signal(backend->signal(X, k, periodic, 1, T), 1, T);
    out.features                      = motion::FeatureFrames(T, backend->feature_dim());
    out.features.values               = features;
    return out;
}

}  // namespace phasefusion::model
