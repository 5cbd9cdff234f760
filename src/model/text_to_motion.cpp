#include "model/text_to_motion.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <future>

#include "compose/frame_clock.h"
#include "compose/phase_mix.h"
#include "compose/repeat_plan.h"
#include "compose/root_motion.h"
#include "core/error.h"
#include "core/log.h"
#include "core/runtime.h"
#include "core/sha256.h"
#include "io/bundle_file.h"
#include "model/infer_backend.h"
#include "model/motion_control.h"
#include "model/text_to_motion_impl.h"
#include "motion/hml_recover.h"
#include "motion/hml_skeleton.h"
#include "motion/rigid_fit.h"
#include "rig/motion_cleanup.h"
#include "text/word_vocabulary.h"

namespace phasefusion::model {
namespace fs = std::filesystem;

TextToMotion::TextToMotion(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextToMotion::TextToMotion(TextToMotion&&) noexcept            = default;
TextToMotion& TextToMotion::operator=(TextToMotion&&) noexcept = default;
TextToMotion::~TextToMotion()                                  = default;

TextToMotion TextToMotion::load(const fs::path& model) {
    PF_EXPECT_INPUT(fs::exists(model), (Where{model.string(), 0, "--model"}), "no such file");
    if (fs::is_directory(model)) return from_backend(InferBackend::load(model), model);
    // One read of the file for its digest, its description and the weights. The digest is a pass
    // over every byte (~10 ms for 16 MB even with the SHA extensions): on a second thread while the
    // weights are converted. On unwinding the future waits for it before the reader goes.
    const io::BundleReader r = io::BundleReader::open(model);
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
    // A WebAssembly build without threads: its libc++ hangs in async|deferred instead of deferring.
    constexpr auto kLaunch = std::launch::deferred;
#else
    constexpr auto kLaunch = std::launch::async | std::launch::deferred;
#endif
    std::future<std::string> digest = std::async(kLaunch, [&r] { return sha256_hex(r.file_bytes()); });

    auto impl         = std::make_unique<Impl>();
    impl->info        = read_model_info(r, model, "");
    impl->backend     = std::make_unique<InferBackend>(infer::InferModel::from_packed(r));
    impl->info.digest = digest.get();
    return TextToMotion(std::move(impl));
}

TextToMotion TextToMotion::from_backend(std::unique_ptr<GenerationBackend> backend, const fs::path& model) {
    auto impl = std::make_unique<Impl>();
    if (fs::is_directory(model)) {
        impl->info.path    = model;
        impl->info.name    = model.filename().string();
        impl->info.digest  = sha256_file(model / "diffusion.pfb");
        impl->info.licence = "unknown (a model folder; pack it with phasefusion pack-model to record one)";
    } else {
        impl->info = read_model_info(model);
    }
    impl->backend = std::move(backend);
    return TextToMotion(std::move(impl));
}

const ModelInfo& TextToMotion::info() const {
    return impl_->info;
}
int TextToMotion::feature_dim() const {
    return impl_->backend->feature_dim();
}
const GenerationBackend& TextToMotion::backend() const {
    return *impl_->backend;
}

std::vector<std::string> TextToMotion::unknown_words(const std::string& text) const {
    std::vector<std::string> out;
    const text::WordVocabulary* vocabulary = impl_->backend->vocabulary();
    if (impl_->backend->text_encoder() != "builtin" || !vocabulary) return out;
    for (const auto& w : text::WordVocabulary::split_words(text)) {
        const auto ids = vocabulary->encode(w, 1);
        if (ids.front() == text::WordVocabulary::kUnknown &&
            std::find(out.begin(), out.end(), w) == out.end())
            out.push_back(w);
    }
    return out;
}

compose::SegmentTiming TextToMotion::predict_timing(const std::string& text) const {
    const auto t = impl_->backend->predict_timing(text);
    // The head's output is a regression: keep it inside what a time grid can use (an untrained or
    // tiny head can say 0.9 frames). Models without timing or period get the old default, 40.
    compose::SegmentTiming s;
    s.period   = t.period > 0 ? std::clamp(t.period, 2.0, 2000.0) : 40.0;
    s.lead_in  = std::clamp(t.lead_in, 0.0, 2000.0);
    s.lead_out = std::clamp(t.lead_out, 0.0, 2000.0);
    return s;
}

std::vector<float> TextToMotion::text_feature(const std::string& text) const {
    return impl_->backend->text_feature(text);
}

int GenerateRequest::n_samplings() const {
    int n = 0;
    for (const auto& s : segments) n += s.mix_text.empty() ? 1 : 2;
    return n;
}

GenerateRequest GenerateRequest::single(std::string text, int n_frames, uint64_t seed) {
    GenerateRequest q;
    PromptSegment s;
    s.text     = std::move(text);
    s.n_frames = n_frames;
    s.seed     = seed;
    q.segments = {std::move(s)};
    return q;
}

namespace {

void validate_request(const GenerateRequest& q, int feature_dim) {
    PF_EXPECT_INPUT(!q.segments.empty(), (Where{"", 0, "segments"}), "nothing to generate: give a text");
    compose::validate_clock({q.fps, q.tempo, 20.0});
    PF_EXPECT_INPUT(q.period == 0 || (q.period >= 1 && q.period <= 100000), (Where{"", 0, "--period"}),
                    "must be a number of frames in [1, 100000], got {}", q.period);
    PF_EXPECT_INPUT(!q.loop || q.segments.size() == 1, (Where{"", 0, "--loop"}),
                    "a loop is one prompt; --then and --loop cannot be combined");
    PF_EXPECT_INPUT(!q.in_place || q.loop, (Where{"", 0, "--in-place"}), "only with --loop");
    PF_EXPECT_INPUT(
        !q.loop || (!q.path && !q.arrive && q.keyframes.empty()), (Where{"", 0, "--loop"}),
        "a loop stays where it is and flows from its last frame into its first; a path, an arrival "
        "or keyframes and a loop cannot be combined");
    PF_EXPECT_INPUT(!q.path || !q.arrive, (Where{"", 0, "--arrive"}),
                    "the path's last point is where the take arrives; give a path or arrive, not both");
    PF_EXPECT_INPUT(q.start_pose.empty() || static_cast<int>(q.start_pose.size()) == feature_dim,
                    (Where{"", 0, "--start-pose"}), "a start pose has {} values, the model expects {}",
                    q.start_pose.size(), feature_dim);
    PF_EXPECT_INPUT(q.blend_frames >= -1 && q.blend_frames <= 2000, (Where{"", 0, "--blend-frames"}),
                    "must be in [0, 2000], got {}", q.blend_frames);
    for (size_t i = 0; i < q.segments.size(); ++i) {
        const auto& s           = q.segments[i];
        const std::string where = fmt::format("segments[{}]", i);
        PF_EXPECT_INPUT(s.n_frames >= 1 && s.n_frames <= 1000000, (Where{"", 0, where + ".frames"}),
                        "must be >= 1, got {}", s.n_frames);
        PF_EXPECT_INPUT(std::isfinite(s.guidance) && s.guidance >= 0 && s.guidance <= 20,
                        (Where{"", 0, where + ".guidance"}), "must be in [0, 20], got {}", s.guidance);
        PF_EXPECT_INPUT(s.blend_frames >= -1 && s.blend_frames <= 2000,
                        (Where{"", 0, where + ".blend_frames"}), "must be in [0, 2000], got {}",
                        s.blend_frames);
        PF_EXPECT_INPUT(
            s.mix_text.empty() || (std::isfinite(s.mix_weight) && s.mix_weight >= 0 && s.mix_weight <= 1),
            (Where{"", 0, where + ".mix.weight"}), "must be in [0, 1], got {}", s.mix_weight);
    }
}

compose::SegmentTiming lerp_timing(const compose::SegmentTiming& a, const compose::SegmentTiming& b,
                                   double w) {
    compose::SegmentTiming t;
    t.period   = (1 - w) * a.period + w * b.period;
    t.lead_in  = (1 - w) * a.lead_in + w * b.lead_in;
    t.lead_out = (1 - w) * a.lead_out + w * b.lead_out;
    return t;
}

// The decoder's receptive field is a few frames (5-tap convolutions); a loop decodes this many model
// frames past each end so that both sides of the seam see the neighbouring cycle.
constexpr int kLoopContext = 32;

}  // namespace

std::vector<float> TextToMotion::sample_phase_params(const PromptSegment& seg, const std::vector<float>& pose,
                                                     const GenerateRequest& q) const {
    // One call per prompt, each from the segment's seed: a mix with weight 0 (1) is then exactly the
    // first (second) prompt's motion, up to the phasor round trip.
    auto sample_one = [&](const std::string& text) {
        infer::SamplingOptions o;
        o.ddpm       = q.ddpm;
        o.steps      = q.steps;
        o.eta        = q.eta;
        o.seed       = seg.seed;
        o.guidance   = seg.guidance;  // 1: the conditional pass alone
        o.pose_scale = q.pose_guidance;
        if (q.on_step) o.on_step = [&] { q.on_step(1, 0); };
        return impl_->backend->sample_phase_params(text, pose, o);  // [3, M]
    };
    std::vector<float> a = sample_one(seg.text);
    if (seg.mix_text.empty()) return a;
    return compose::mix_phase_params(a, sample_one(seg.mix_text), seg.mix_weight);
}

namespace {

// The pipeline of TextToMotion::generate, stage by stage: plan -> sample -> signal -> decode ->
// recover -> clean. Each stage is a function of what the ones before it made.

// Stage 1, plan: each segment's timing and time grid in model frames (local to its start), its
// output frames, and the joins between segments in model time with their cross-fade windows.
struct TimelinePlan {
    std::vector<GeneratedSegment> segments;
    std::vector<int> n_out;  // output frames per segment
    int n_total     = 0;
    int loop_cycles = 0;
    std::vector<double> joins, windows;  // model frames
};

// Stage 3, signal: the phase signal of the whole timeline on the decoder's lattice, on the rows
// that are decoded (one cycle of a periodic stretch, compose/repeat_plan.h).
struct LatticeSignal {
    compose::LatticePlan lattice;
    compose::RepeatPlan repeats;
    std::vector<float> values;  // [G, Tc, C], Tc = repeats.decoded.size()
    int n_read = 0;             // output frames read off the lattice (a loop: one past its end)
};

// Stage 5, recover: joints from the features; a loop's extra frame split off.
struct RecoveredMotion {
    motion::FeatureFrames features;  // [T, D]
    motion::JointPositions joints;   // [T, J, 3]
    motion::FeatureFrames next_features;
    motion::JointPositions loop_next;  // [1, J, 3] a loop's next cycle's first frame; else empty
};

// A segment's support on the lattice: where its weight is not 0, from half the window before its
// start to half the window after its end (a timeline of many long segments stays linear in memory).
struct Support {
    int m_lo = 0, m_hi = 0;  // [m_lo, m_hi) of every sub-grid
    std::vector<float> k, w;
    std::vector<uint8_t> per;  // [G, m_hi - m_lo]
};

class GeneratePipeline {
  public:
    GeneratePipeline(const TextToMotion& model, const GenerationBackend& backend, const GenerateRequest& q)
        : model_(model), backend_(backend), q_(q), step_(compose::FrameClock{q.fps, q.tempo, 20.0}.step()) {}

    TimelinePlan plan() const;
    std::vector<std::vector<float>> sample(const TimelinePlan& plan, int& n_denoiser_calls) const;
    LatticeSignal signal(const TimelinePlan& plan, const std::vector<std::vector<float>>& X) const;
    motion::FeatureFrames decode(const LatticeSignal& signal) const;
    RecoveredMotion recover(motion::FeatureFrames features, int n_total) const;

  private:
    motion::FeatureFrames decode_segment(const std::vector<float>& x, const compose::TimeGrid& grid,
                                         int first, int end) const;
    Support support_of(const TimelinePlan& plan, size_t i, const compose::LatticePlan& lattice) const;

    const TextToMotion& model_;
    const GenerationBackend& backend_;
    const GenerateRequest& q_;
    const double step_;
};

TimelinePlan GeneratePipeline::plan() const {
    const auto& q  = q_;
    const size_t n = q.segments.size();
    TimelinePlan p;
    p.n_out.resize(n);
    for (size_t i = 0; i < n; ++i) p.n_out[i] = q.segments[i].n_frames;
    p.segments.resize(n);
    int start = 0;
    for (size_t i = 0; i < n; ++i) {
        const auto& s = q.segments[i];
        auto& g       = p.segments[i];
        g.text        = s.text;
        g.predicted   = model_.predict_timing(s.text);
        if (!s.mix_text.empty())
            g.predicted = lerp_timing(g.predicted, model_.predict_timing(s.mix_text), s.mix_weight);
        compose::SegmentTiming timing = g.predicted;
        if (q.period > 0) {
            timing.period = q.period;
        } else if (!q.loop) {
            // Whole model frames (at most half a frame off, 1.4 % of a 36-frame walk cycle): the
            // cycles then repeat row for row and are decoded once (compose/repeat_plan.h).
            timing.period = std::round(timing.period);
        }
        if (q.loop) {
            // Whole cycles nearest the length asked for; the period gives way (not the fps or tempo).
            const int cycles = std::max(1, static_cast<int>(std::lround(p.n_out[i] * step_ / timing.period)));
            p.n_out[i]       = std::max(2, static_cast<int>(std::lround(cycles * timing.period / step_)));
            g.grid = compose::loop_time_grid(std::max(1, static_cast<int>(std::lround(p.n_out[i] * step_))),
                                             p.n_out[i] * step_ / cycles);
            p.loop_cycles = cycles;
        } else {
            if (i > 0 || !q.start_pose.empty()) timing.lead_in = 0;  // it starts from a given pose
            if (i + 1 < n) timing.lead_out = 0;                      // it hands over to the next
            // The last segment's lead-out ends on the last whole model frame its output reaches, so
            // that at shared instants every fps reads the same signal (60 fps frame 3j is 20 fps frame j).
            const int n_model = i + 1 < n ? std::max(1, static_cast<int>(std::lround(p.n_out[i] * step_)))
                                          : static_cast<int>(std::floor((p.n_out[i] - 1) * step_ + 1e-9)) + 1;
            g.grid            = compose::plan_time_grid(n_model, timing);
        }
        g.start_frame = start;
        start += p.n_out[i];
        g.end_frame = start;
    }
    p.n_total = start;
    // Joins in model time and their windows, shrunk to fit between the joins beside them.
    for (size_t i = 1; i < n; ++i) {
        const int bf = q.segments[i].blend_frames >= 0 ? q.segments[i].blend_frames : q.blend_frames;
        double W     = bf >= 0 ? bf * step_ : kDefaultBlendFrames;
        W            = std::min({W, p.n_out[i - 1] * step_, p.n_out[i] * step_});
        p.joins.push_back(p.segments[i].start_frame * step_);
        p.windows.push_back(W);
        p.segments[i].blend_frames = static_cast<int>(std::lround(W / step_));
    }
    return p;
}

// Model frames [first, end) of one segment alone, raw.
motion::FeatureFrames GeneratePipeline::decode_segment(const std::vector<float>& x,
                                                       const compose::TimeGrid& grid, int first,
                                                       int end) const {
    const int n_frames = end - first;
    std::vector<float> k(n_frames);
    std::vector<uint8_t> per(n_frames);
    for (int t = 0; t < n_frames; ++t) {
        const auto p = compose::time_grid_at(grid, first + t);
        k[t]         = p.k;
        per[t]       = p.periodic ? 1 : 0;
    }
    motion::FeatureFrames f(n_frames, backend_.feature_dim());
    f.values = backend_.decode_signal(backend_.signal(x, k, per, 1, n_frames), 1, n_frames);
    return f;
}

// Stage 2, sample: phase parameters per segment [3, M], in order, each later segment from the pose
// its predecessor reaches at the join.
std::vector<std::vector<float>> GeneratePipeline::sample(const TimelinePlan& p, int& n_denoiser_calls) const {
    const auto& q         = q_;
    const size_t n        = q.segments.size();
    const int total_steps = q.n_samplings() * (q.ddpm ? backend_.diffusion_steps() : q.steps);
    int done              = 0;
    GenerateRequest opts  = q;
    opts.on_step          = [&](int, int) {
        ++done;
        if (q.on_step) q.on_step(done, total_steps);
    };
    std::vector<std::vector<float>> X(n);
    for (size_t i = 0; i < n; ++i) {
        std::vector<float> pose = i == 0 ? q.start_pose : std::vector<float>{};
        if (i > 0 && q.join_pose) {
            const int L = static_cast<int>(std::lround(p.joins[i - 1] - (i >= 2 ? p.joins[i - 2] : 0.0))) + 1;
            // A few frames past the join, so that the pose is not the decoder's padded edge; from
            // the first frame the pose depends on (a long segment is not decoded for one frame).
            const int first         = std::max(0, L - 1 - backend_.receptive_radius());
            motion::FeatureFrames f = decode_segment(X[i - 1], p.segments[i - 1].grid, first, L + 8);
            pose.assign(f.row(L - 1 - first), f.row(L - 1 - first) + f.dim);
        }
        if (i == 0 && !q.start_pose.empty()) {
            GenerateRequest first = opts;
            first.pose_guidance   = q.start_pose_guidance;
            X[i]                  = model_.sample_phase_params(q.segments[i], pose, first);
        } else {
            X[i] = model_.sample_phase_params(q.segments[i], pose, opts);
        }
    }
    n_denoiser_calls = done;
    return X;
}

Support GeneratePipeline::support_of(const TimelinePlan& p, size_t i,
                                     const compose::LatticePlan& plan) const {
    const size_t n = p.segments.size();
    const int G = plan.density, Tm = plan.n_m;
    Support u;
    const double t0 = p.segments[i].start_frame * step_;
    u.m_hi          = Tm;
    if (n > 1) {
        // In double and clamped before the conversion: the open ends are +-infinity.
        const double lo = i > 0 ? p.joins[i - 1] - p.windows[i - 1] / 2 - plan.m_first - 1 : 0.0;
        const double hi =
            i + 1 < n ? p.joins[i] + p.windows[i] / 2 - plan.m_first + 1 : static_cast<double>(Tm);
        u.m_lo = static_cast<int>(std::clamp(std::floor(lo), 0.0, static_cast<double>(Tm)));
        u.m_hi =
            static_cast<int>(std::clamp(std::ceil(hi), static_cast<double>(u.m_lo), static_cast<double>(Tm)));
    }
    const int len = u.m_hi - u.m_lo;
    u.k.resize(static_cast<size_t>(G) * len);
    u.w.assign(u.k.size(), 1.f);
    u.per.resize(u.k.size());
    for (int g = 0; g < G; ++g)
        for (int m = 0; m < len; ++m) {
            const double t   = plan.time_of(g, u.m_lo + m);
            const auto at    = compose::time_grid_at(p.segments[i].grid, t - t0);
            const size_t idx = static_cast<size_t>(g) * len + m;
            u.k[idx]         = at.k;
            u.per[idx]       = at.periodic ? 1 : 0;
            if (n > 1) u.w[idx] = static_cast<float>(compose::segment_weights(t, p.joins, p.windows)[i]);
        }
    return u;
}

// Rows where a segment alone plays whole cycles of a whole number of frames repeat
// (compose/repeat_plan.h): on every sub-grid, periodic and at weight 1.
void add_repeat_runs(const Support& u, int G, double period, std::vector<compose::RepeatRun>& runs) {
    if (period < 1 || period != std::floor(period)) return;
    const int len = u.m_hi - u.m_lo;
    int begin     = -1;
    for (int m = 0; m <= len; ++m) {
        bool alone = m < len;
        for (int g = 0; alone && g < G; ++g) {
            const size_t idx = static_cast<size_t>(g) * len + m;
            alone            = u.per[idx] && u.w[idx] == 1.f;
        }
        if (alone && begin < 0) begin = m;
        if (!alone && begin >= 0) {
            runs.push_back({u.m_lo + begin, u.m_lo + m, static_cast<int>(period)});
            begin = -1;
        }
    }
}

LatticeSignal GeneratePipeline::signal(const TimelinePlan& p,
                                       const std::vector<std::vector<float>>& X) const {
    const size_t n = p.segments.size();
    const int C    = backend_.signal_channels();
    LatticeSignal out;
    out.n_read  = q_.loop ? p.n_total + 1 : p.n_total;
    out.lattice = compose::plan_lattice(out.n_read, step_, 0, q_.loop ? kLoopContext : 0);
    const int G = out.lattice.density, Tm = out.lattice.n_m;
    std::vector<Support> support(n);
    std::vector<compose::RepeatRun> runs;
    for (size_t i = 0; i < n; ++i) {
        support[i] = support_of(p, i, out.lattice);
        if (!q_.decode_every_row) add_repeat_runs(support[i], G, p.segments[i].grid.period, runs);
    }
    out.repeats           = compose::plan_repeats(Tm, runs, backend_.receptive_radius());
    const int Tc          = static_cast<int>(out.repeats.decoded.size());
    std::vector<float>& S = out.values;
    for (size_t i = 0; i < n; ++i) {
        const Support& u = support[i];
        const int len    = u.m_hi - u.m_lo;
        const auto first = std::lower_bound(out.repeats.decoded.begin(), out.repeats.decoded.end(), u.m_lo);
        const auto last  = std::lower_bound(first, out.repeats.decoded.end(), u.m_hi);
        const int c0     = static_cast<int>(first - out.repeats.decoded.begin()),
                  lc     = static_cast<int>(last - first);
        if (lc == 0) continue;
        std::vector<float> k(static_cast<size_t>(G) * lc), w(k.size());
        std::vector<uint8_t> per(k.size());
        for (int g = 0; g < G; ++g)
            for (int c = 0; c < lc; ++c) {
                const size_t from = static_cast<size_t>(g) * len + (out.repeats.decoded[c0 + c] - u.m_lo);
                const size_t to   = static_cast<size_t>(g) * lc + c;
                k[to]             = u.k[from];
                per[to]           = u.per[from];
                w[to]             = u.w[from];
            }
        std::vector<float> Si = backend_.signal(X[i], k, per, G, lc);  // [G, lc, C]
        if (n == 1) {
            S = std::move(Si);
            continue;
        }
        if (S.empty()) S.assign(static_cast<size_t>(G) * Tc * C, 0.f);
        for (int g = 0; g < G; ++g)
            for (int c = 0; c < lc; ++c) {
                const float wt   = w[static_cast<size_t>(g) * lc + c];
                const float* src = &Si[(static_cast<size_t>(g) * lc + c) * C];
                float* dst       = &S[(static_cast<size_t>(g) * Tc + c0 + c) * C];
                for (int j = 0; j < C; ++j) dst[j] += wt * src[j];
            }
    }
    return out;
}

// Stage 4, decode: one decoder pass over the lattice, the output frames read off it, increments
// per output frame, a loop's root made periodic.
motion::FeatureFrames GeneratePipeline::decode(const LatticeSignal& s) const {
    const int D = backend_.feature_dim(), G = s.lattice.density;
    const int Tc                 = static_cast<int>(s.repeats.decoded.size());
    const std::vector<float> raw = backend_.decode_signal(s.values, G, Tc);  // [G, Tc, D]
    motion::FeatureFrames f(s.n_read, D);
    const float* base = raw.data();
    for (int j = 0; j < s.n_read; ++j) {
        const auto& r  = s.lattice.reads[j];
        const float* a = base + (static_cast<size_t>(r.g0) * Tc + s.repeats.source[r.m0]) * D;
        const float* b = base + (static_cast<size_t>(r.g1) * Tc + s.repeats.source[r.m1]) * D;
        float* dst     = f.row(j);
        for (int c = 0; c < D; ++c) dst[c] = r.w1 == 0.f ? a[c] : a[c] + r.w1 * (b[c] - a[c]);
    }
    compose::scale_frame_increments(f, step_);
    if (q_.loop) compose::fix_loop_root(f, s.n_read - 1, q_.in_place);
    return f;
}

RecoveredMotion GeneratePipeline::recover(motion::FeatureFrames f, int n_total) const {
    const auto& sk =
        f.dim == motion::kit_skeleton().feature_dim() ? motion::kit_skeleton() : motion::t2m_skeleton();
    RecoveredMotion out;
    out.joints = motion::recover_from_ric(f, sk.n_joints());
    if (q_.loop) {
        const int J = out.joints.n_joints, D = f.dim;
        out.loop_next = motion::JointPositions(1, J);
        for (int j = 0; j < J; ++j) out.loop_next.set(0, j, out.joints.at(n_total, j));
        out.next_features = motion::FeatureFrames(1, D);
        std::copy(f.row(n_total), f.row(n_total) + D, out.next_features.row(0));
        out.joints.n_frames = n_total;
        out.joints.xyz.resize(static_cast<size_t>(n_total) * J * 3);
        f.n_frames = n_total;
        f.values.resize(static_cast<size_t>(n_total) * D);
    }
    out.features = std::move(f);
    return out;
}

}  // namespace

namespace {

// Stages 1-5 (plan -> sample -> signal -> decode -> recover): the take before control and clean-up.
RawTake run_take(const TextToMotion& model, const GenerationBackend& backend, const GenerateRequest& q) {
    const GeneratePipeline pipeline(model, backend, q);
    TimelinePlan plan = pipeline.plan();
    RawTake take;
    GeneratedMotion& out                    = take.motion;
    const std::vector<std::vector<float>> X = pipeline.sample(plan, out.n_denoiser_calls);
    const LatticeSignal signal              = pipeline.signal(plan, X);
    RecoveredMotion motion                  = pipeline.recover(pipeline.decode(signal), plan.n_total);
    out.fps                                 = q.fps;
    out.segments                            = std::move(plan.segments);
    out.loop_cycles                         = plan.loop_cycles;
    out.features                            = std::move(motion.features);
    out.joints                              = std::move(motion.joints);
    out.loop_next                           = std::move(motion.loop_next);
    take.next_features                      = std::move(motion.next_features);
    return take;
}

}  // namespace

GeneratedMotion TextToMotion::generate(const GenerateRequest& q) const {
    validate_request(q, feature_dim());
    const GenerationBackend& backend = *impl_->backend;
    backend.set_threads(q.threads > 0 ? q.threads : runtime_threads());
    auto run            = [&](const GenerateRequest& r) { return run_take(*this, backend, r); };
    RawTake take        = q.path || q.arrive ? take_along_path(q, run) : run(q);  // stages 1-5, then the path
    GeneratedMotion out = std::move(take.motion);
    if (q.cleanup) clean_generated_motion(out, q, &take.next_features);  // stage 6
    meet_key_poses(out, q);                                              // stage 7
    return out;
}

void clean_generated_motion(GeneratedMotion& m, const GenerateRequest& q,
                            const motion::FeatureFrames* next_features) {
    const auto& sk = motion::t2m_skeleton();
    if (m.features.dim != sk.feature_dim() || m.joints.n_frames == 0) return;
    // Bones folded to a point (an untrained model) have no rigid fit: the motion stays raw, and the
    // outputs say so (no contacts, no "cleanup" in the provenance).
    if (!motion::has_rigid_fit(m.joints, sk) || (q.loop && !motion::has_rigid_fit(m.loop_next, sk))) {
        log::warn("generate", "the motion has a bone of zero length; left without the clean-up");
        return;
    }
    m.raw_joints = m.joints;
    rig::CleanedMotion c;
    if (q.loop && next_features && m.loop_next.n_frames == 1 && m.joints.n_frames >= 2) {
        const motion::JointPositions raw = motion::concat_frames(m.joints, m.loop_next);
        motion::FeatureFrames f(m.features.n_frames + 1, m.features.dim);
        std::copy(m.features.values.begin(), m.features.values.end(), f.values.begin());
        std::copy(next_features->values.begin(), next_features->values.end(), f.values.end() - f.dim);
        c           = rig::clean_loop(raw, f, m.fps, q.in_place);
        m.loop_next = std::move(c.loop_next);
    } else {
        rig::CleanupOptions options;
        if (!q.keyframes.empty()) options.rest = rig::rest_of_key_pose(key_poses_of(q).front());
        c = rig::clean_motion(m.joints, m.features, m.fps, options);
    }
    m.joints   = std::move(c.joints);
    m.contacts = std::move(c.contacts.on);
}

}  // namespace phasefusion::model
