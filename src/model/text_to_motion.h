#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compose/time_grid.h"
#include "compose/timeline.h"
#include "model/model_file.h"
#include "motion/feature_frames.h"
#include "motion/joint_positions.h"

namespace phasefusion::phase {
class PhaseCodec;
}

namespace phasefusion::model {

class GenerationBackend;

// Defaults chosen by measurement (phasefusion eval-compose, docs/composition.md): the join window in
// model frames (20 fps), the lowest Peak Jerk and Area Under Jerk of the windows tried (0-30), and
// the guidance weight of the pose a join starts from, which keeps most of the pose's smoothing at a
// third of the paper's drift away from the new prompt.
inline constexpr int kDefaultBlendFrames     = 30;
inline constexpr double kDefaultPoseGuidance = 0.5;
// DDIM steps: 5, 10, 20 and 50 give the same R-precision, FID, MM-Dist and transition metrics on our
// test split within their replication spread (docs/evaluation.md, "DDIM steps"); 10 keeps a margin
// over the fewest that held, at a fifth of the paper's 50 steps' denoiser calls.
inline constexpr int kDefaultSteps = 10;
// What a request that says nothing gets, in every front end (`generate`, the server, its streams and
// /v1/model's "defaults"): the model's own rate and tempo, the guidance the paper samples with, seed 0.
inline constexpr double kDefaultFps      = 20;
inline constexpr double kDefaultTempo    = 1;
inline constexpr double kDefaultGuidance = 2.5;
inline constexpr uint64_t kDefaultSeed   = 0;

// One prompt of a request: its text, its length in output frames, and how it is sampled.
struct PromptSegment {
    std::string text;
    int n_frames     = 196;  // at the request's fps
    uint64_t seed    = kDefaultSeed;
    double guidance  = kDefaultGuidance;
    int blend_frames = -1;  // the join into this segment, output frames; -1: the request's
    // Paper fig. 3: blend this prompt's phase parameters with another's (compose/phase_mix.h).
    std::string mix_text;
    double mix_weight = 0.5;

    // The fields a plan usually sets, the others at their defaults (a brace list that stops early
    // leaves them to -Wmissing-field-initializers).
    static PromptSegment of(std::string text, int n_frames, uint64_t seed) {
        PromptSegment s;
        s.text     = std::move(text);
        s.n_frames = n_frames;
        s.seed     = seed;
        return s;
    }
    static PromptSegment of(std::string text, int n_frames, uint64_t seed, double guidance) {
        PromptSegment s = of(std::move(text), n_frames, seed);
        s.guidance      = guidance;
        return s;
    }
};

// Text to motion (paper 3.4): per segment, text features -> DDIM/DDPM with classifier-free
// guidance -> phase parameters X -> the time grid of the predicted timing (compose/time_grid.h).
// Each later segment is sampled conditioned on the pose where the one before it ends (its motion
// continued one frame past its end); the segments' phase signals are cross-faded over a window
// centred on each join and the PAE decoder runs once over the whole signal, so the join has no step
// and the root (integrated from the features' increments) is continuous. Any fps and tempo read the
// signal at fractional model times (compose/frame_clock.h). One diffusion call per segment and
// prompt, for any length.
struct GenerateRequest {
    std::vector<PromptSegment> segments;  // at least one, played in order
    double fps   = kDefaultFps;           // [1, 240]
    double tempo = kDefaultTempo;         // [0.5, 2]
    // A whole number of cycles whose last frame flows into the first: no ramps, the mean yaw change
    // removed (constant drift); in_place also removes the root's xz motion and yaw. One segment only.
    bool loop     = false;
    bool in_place = false;
    std::vector<float> start_pose;  // raw feature frame [D] at the model's fps for segment 0; empty: none
    bool join_pose = true;          // condition later segments on the pose before them (ablation: off)
    // Guidance weight of a start pose (diffusion/guidance.h, pose_scale); < 0: the segment's text
    // guidance, the paper's T(j, c) against T(null, null). The default was measured (docs/composition.md):
    // the paper's weight drags the previous prompt's content (a raised arm) into the next segment.
    double pose_guidance = kDefaultPoseGuidance;
    // The same for a given start_pose: there the pose is what the user asked for, so it is guided as
    // strongly as the text by default (the paper's formula), which halves its distance to frame 0.
    double start_pose_guidance = -1;
    int blend_frames           = -1;     // default window per join, output frames; -1: kDefaultBlendFrames
    bool ddpm                  = false;  // else DDIM
    int steps                  = kDefaultSteps;  // DDIM steps
    double eta                 = 0;
    double period = 0;  // model frames; > 0 overrides the predicted period (the ramps stay predicted)
    int threads   = 0;  // 0: all cores
    // Decode every lattice row instead of one cycle of each periodic stretch (compose/repeat_plan.h):
    // the reference the repetition is tested and measured against.
    bool decode_every_row = false;
    // The clean-up stage (rig/motion_cleanup.h): one rigid skeleton, foot contacts, feet pinned
    // while they touch. Off: the joints as the features recover them (the bytes of earlier builds).
    bool cleanup = true;
    // Control (model/motion_control.h, docs/control.md): a path on the floor to follow, or a spot to
    // arrive at, and full-body poses to meet at output frames.
    std::optional<compose::PathSpec> path;
    std::optional<compose::ArriveSpec> arrive;
    std::vector<compose::KeyframeSpec> keyframes;
    std::function<void(int done, int total)> on_step;

    static GenerateRequest single(std::string text, int n_frames, uint64_t seed = 0);
    // Diffusion samplings it runs: one per segment, two for a segment with a mix.
    int n_samplings() const;
};

struct GeneratedSegment {
    std::string text;
    int start_frame = 0, end_frame = 0;  // output frames [start, end)
    int blend_frames = 0;                // the window of the join into it, output frames
    compose::SegmentTiming predicted;    // what the timing head said for the text (mixed if mixed)
    compose::TimeGrid grid;              // what was used, in model frames
};

// What following a path did (model/motion_control.h).
struct PathReport {
    double length_m     = 0;  // the followed curve's length
    double own_travel_m = 0;  // the take's own travel before it was laid along the path
    double tempo        = 0;  // the tempo the take was generated at
    int passes          = 0;  // pipeline runs it took to fit the length
};

struct GeneratedMotion {
    motion::FeatureFrames features;  // [T, D] raw, increments per output frame
    motion::JointPositions joints;   // [T, 22, 3] metres, Y up; cleaned unless the request said not
    // With the clean-up: the joints as the features recover them (bones stretch) and the foot
    // contacts [T, 4] as locked (left ankle, left toe, right ankle, right toe; 0 or 1).
    motion::JointPositions raw_joints;
    std::vector<uint8_t> contacts;
    std::vector<GeneratedSegment> segments;
    double fps = 20;
    // A loop: its cycles and the first frame of the next cycle [1, 22, 3] (the seam's other side).
    int loop_cycles = 0;
    motion::JointPositions loop_next;
    int n_denoiser_calls = 0;
    std::optional<PathReport> path;
};

// The clean-up stage on motion the pipeline made (generate calls it unless request.cleanup is off;
// continue_motion after it places the motion): joints onto one rigid skeleton with planted feet,
// raw_joints and contacts filled. A loop needs `next_features`, the feature frame after its last
// (its joints are motion.loop_next). Only for 22-joint motion; others are left as they are.
void clean_generated_motion(GeneratedMotion& motion, const GenerateRequest& request,
                            const motion::FeatureFrames* next_features = nullptr);

class TextToMotion {
  public:
    // A packed model file (model_file.h) or a MODEL_DIR with pae.pfb and diffusion.pfb, on the
    // torch-free runtime (src/infer; model/infer_backend.h). Torch-free: pf_generate.
    static TextToMotion load(const std::filesystem::path& model);
    // The same model on libtorch (model/torch_backend.h): CLIP models, and the reference the
    // torch-free runtime is tested against. Defined in pf_model (libtorch).
    static TextToMotion load_torch(const std::filesystem::path& model);
    // The pipeline over any backend; `model` names the file for info().
    static TextToMotion from_backend(std::unique_ptr<GenerationBackend> backend,
                                     const std::filesystem::path& model);
    TextToMotion(TextToMotion&&) noexcept;
    TextToMotion& operator=(TextToMotion&&) noexcept;
    ~TextToMotion();

    GeneratedMotion generate(const GenerateRequest& request) const;
    // The sampled phase parameters of one prompt [3, M] (a, p, o), optionally from a start pose.
    std::vector<float> sample_phase_params(const PromptSegment& segment, const std::vector<float>& start_pose,
                                           const GenerateRequest& options) const;
    compose::SegmentTiming predict_timing(const std::string& text) const;
    // Words of the text the model's vocabulary does not have (they read as <unk>).
    std::vector<std::string> unknown_words(const std::string& text) const;

    const ModelInfo& info() const;  // for a MODEL_DIR: name = the folder, digest of diffusion.pfb
    int feature_dim() const;
    // The text encoder's feature of a caption [C] (nearest-caption checks).
    std::vector<float> text_feature(const std::string& text) const;
    // The PAE (decoder only for a packed file) on libtorch, loaded on first use when the backend is
    // the torch-free one. Defined in pf_model (libtorch).
    const phase::PhaseCodec& codec() const;
    const GenerationBackend& backend() const;

  private:
    struct Impl;
    explicit TextToMotion(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace phasefusion::model
