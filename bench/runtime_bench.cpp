// The torch-free runtime (src/infer) beside the libtorch path, same model file, same requests, one
// JSON object: per-step denoiser time (the guided 2-row forward), text encoding, decode (frames/s),
// whole text -> joints request at 196 and 1960 frames (and the same decoding every lattice row
// instead of one cycle per periodic stretch), for the CPU configuration (the bundled model)
// and the paper's (an 8 x 512 denoiser with random weights built here: per step and 50 DDIM steps),
// and the exactness table: per-stage max abs error between the two paths on the bundled model.
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "bench_args.h"
#include "diffusion/diffusion_model.h"
#include "infer/blas_library.h"
#include "infer/compute_threads.h"
#include "infer/dense_ops.h"
#include "infer/normal_rng.h"
#include "io/bundle_file.h"
#include "model/infer_backend.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"
#include "model/torch_backend.h"
#include "text/word_vocabulary.h"
#include "timing.h"

using namespace phasefusion;
using nlohmann::json;

namespace {

double max_abs(const std::vector<float>& a, const std::vector<float>& b) {
    double e = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, std::abs(double(a[i]) - b[i]));
    return a.size() == b.size() ? e : INFINITY;
}

// A time on both paths; speedup = torch / infer (> 1: the torch-free path is faster).
json pair(double torch_v, double infer_v) {
    return {{"torch", torch_v}, {"infer", infer_v}, {"speedup", infer_v > 0 ? torch_v / infer_v : 0}};
}
// A rate on both paths; speedup = infer / torch.
json rate_pair(double torch_v, double infer_v) {
    return {{"torch", torch_v}, {"infer", infer_v}, {"speedup", torch_v > 0 ? infer_v / torch_v : 0}};
}

// One guided denoiser call (conditional and unconditional rows in one forward) on each path.
json denoiser_step(const diffusion::DiffusionModel& dm, const infer::Denoiser& den, int text_dim, int reps) {
    const int M = dm.n_phases, P = dm.pose_dim;
    infer::NormalRng r(1);
    std::vector<float> x(2 * 3 * M), text(text_dim), out(x.size());
    r.fill(x.data(), x.size());
    r.fill(text.data(), text.size());
    torch::NoGradGuard ng;
    diffusion::Condition c;
    c.text      = torch::from_blob(text.data(), {1, text_dim}).repeat({2, 1});
    c.pose      = torch::zeros({2, P});
    c.keep_text = torch::tensor(std::vector<uint8_t>{1, 0}).to(torch::kBool);
    c.keep_pose = torch::zeros({2}, torch::kBool);
    auto xt     = torch::from_blob(x.data(), {2, 3, M});
    auto nt     = torch::full({2}, 500, torch::kLong);
    auto pred   = dm.predictor();
    auto t      = bench::time_it([&] { pred(xt, nt, c); }, reps);
    auto tokens = den.condition_tokens(text.data(), nullptr), un = den.condition_tokens(nullptr, nullptr);
    tokens.insert(tokens.end(), un.begin(), un.end());
    auto i = bench::time_it([&] { den.forward(x.data(), 2, 500, tokens.data(), out.data()); }, reps);
    return pair(t.median_ms, i.median_ms);
}

// Max abs error of one 3-row denoiser forward (conditional with a pose, text only, unconditional).
double denoiser_error(const diffusion::DiffusionModel& dm, const infer::Denoiser& den, int text_dim) {
    const int M = dm.n_phases, P = dm.pose_dim;
    infer::NormalRng r(4);
    std::vector<float> x(3 * 3 * M), text(text_dim), pose(P), out(x.size());
    r.fill(x.data(), x.size());
    r.fill(text.data(), text.size());
    r.fill(pose.data(), pose.size());
    torch::NoGradGuard ng;
    diffusion::Condition c;
    c.text      = torch::from_blob(text.data(), {1, text_dim}).repeat({3, 1});
    c.pose      = torch::from_blob(pose.data(), {1, P}).repeat({3, 1});
    c.keep_text = torch::tensor(std::vector<uint8_t>{1, 1, 0}).to(torch::kBool);
    c.keep_pose = torch::tensor(std::vector<uint8_t>{1, 0, 0}).to(torch::kBool);
    auto t = dm.predictor()(torch::from_blob(x.data(), {3, 3, M}), torch::full({3}, 700, torch::kLong), c)
                 .contiguous();
    auto tokens = den.condition_tokens(text.data(), pose.data());
    auto t2 = den.condition_tokens(text.data(), nullptr), t3 = den.condition_tokens(nullptr, nullptr);
    tokens.insert(tokens.end(), t2.begin(), t2.end());
    tokens.insert(tokens.end(), t3.begin(), t3.end());
    den.forward(x.data(), 3, 700, tokens.data(), out.data());
    return max_abs(std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel()), out);
}

}  // namespace

int main(int argc, char** argv) {
    // libtorch has loaded OpenBLAS already: choose its kernels as generate's runtime would, and
    // start again so that the library reads them (blas_library.h).
    if (const std::string coretype = infer::preferred_openblas_coretype(); !coretype.empty()) {
        ::setenv("OPENBLAS_CORETYPE", coretype.c_str(), 1);
        ::execv("/proc/self/exe", argv);
    }
    const auto args = bench::parse_bench_args(
        argc, argv,
        "bench_runtime [--threads N] [--quick]: torch-free runtime vs libtorch, one JSON object\n"
        "  --threads N  threads of both runtimes (default 2)\n  --quick      fewer repetitions\n",
        true);
    const int threads = args.threads > 0 ? args.threads : 2;
    const int reps    = args.quick ? 3 : 11;
    torch::set_num_threads(threads);
    infer::set_blas_threads(threads);
    infer::ComputeThreads::set_count(threads);
    const auto path = model::default_model_path();
    json out        = {{"threads", threads}, {"batch", 1}, {"model", path.string()}};
    // OpenBLAS's kernels, both paths: what blas_library.h chooses for generate, or the user's.
    const char* coretype = std::getenv("OPENBLAS_CORETYPE");
    out["blas_coretype"] = coretype ? coretype : "library default";

    // CPU configuration: the bundled model on both backends.
    auto tb  = model::TorchBackend::load(path);
    auto ib  = model::InferBackend::load(path);
    json cpu = {{"config", "bundled model (4 x 256 denoiser, 2 x 256 text encoder, 256-channel decoder)"}};
    const std::string text = "a person walks forward and waves";
    {
        auto t                  = bench::time_it([&] { tb->text_feature(text); }, reps * 3);
        auto i                  = bench::time_it([&] { ib->text_feature(text); }, reps * 3);
        cpu["text_encoding_ms"] = pair(t.median_ms, i.median_ms);
    }
    cpu["denoiser_step_ms"] = denoiser_step(tb->generator().model(), ib->model().denoiser(),
                                            ib->model().text_encoder().dim(), reps * 5);
    {
        infer::SamplingOptions o;
        o.seed  = 1;
        auto X  = ib->sample_phase_params(text, {}, o);
        json dj = json::object();
        for (int T : {196, 1960}) {
            std::vector<float> k(T);
            std::vector<uint8_t> per(T, 1);
            for (int f = 0; f < T; ++f) k[f] = static_cast<float>(f / 72.0);
            const auto S = ib->signal(X, k, per, 1, T);
            auto t = bench::time_it([&] { tb->decode_signal(tb->signal(X, k, per, 1, T), 1, T); }, reps);
            auto i = bench::time_it([&] { ib->decode_signal(ib->signal(X, k, per, 1, T), 1, T); }, reps);
            dj[std::to_string(T)] = {
                {"frames_per_s", rate_pair(T / (t.median_ms / 1000), T / (i.median_ms / 1000))},
                {"ms", pair(t.median_ms, i.median_ms)}};
        }
        cpu["decode"] = dj;
    }
    {
        auto gt = model::TextToMotion::load_torch(path), gi = model::TextToMotion::load(path);
        json rj = json::object();
        double ms[2][2];
        for (int li = 0; li < 2; ++li) {
            const int T           = li == 0 ? 196 : 1960;
            auto q                = model::GenerateRequest::single("a person walks forward", T, 0);
            q.threads             = threads;
            auto t                = bench::time_it([&] { gt.generate(q); }, reps);
            auto i                = bench::time_it([&] { gi.generate(q); }, reps);
            ms[li][0]             = t.median_ms;
            ms[li][1]             = i.median_ms;
            rj[std::to_string(T)] = {{"ms", pair(t.median_ms, i.median_ms)}, {"steps", q.steps}};
            // The same request decoding every lattice row, not one cycle per periodic stretch.
            auto every             = q;
            every.decode_every_row = true;
            auto te                = bench::time_it([&] { gt.generate(every); }, reps);
            auto ie                = bench::time_it([&] { gi.generate(every); }, reps);
            rj[std::to_string(T)]["ms_decoding_every_row"] = pair(te.median_ms, ie.median_ms);
            const auto a = gi.generate(q), b = gi.generate(every);
            const double fe = max_abs(a.features.values, b.features.values);
            double je       = 0;
            for (size_t j = 0; j < a.joints.xyz.size(); ++j)
                je = std::max(je, std::abs(a.joints.xyz[j] - b.joints.xyz[j]));
            rj[std::to_string(T)]["repeat_vs_every_row_max_abs"] = {{"features", fe},
                                                                    {"joints_mm", je * 1000}};
        }
        rj["ratio_1960_over_196"]     = {{"torch", ms[1][0] / ms[0][0]}, {"infer", ms[1][1] / ms[0][1]}};
        cpu["request_text_to_joints"] = rj;

        // The clean-up stage alone (rig/motion_cleanup.h) on a 200-frame walk: what the requests
        // above include beside decoding.
        {
            auto q         = model::GenerateRequest::single("a person walks forward", 200, 1);
            q.threads      = threads;
            q.cleanup      = false;
            const auto raw = gi.generate(q);
            const auto c   = bench::time_it(
                [&] {
                    model::GeneratedMotion m = raw;
                    model::clean_generated_motion(m, q);
                },
                10 * reps);
            cpu["cleanup_ms_per_200_frames"] = {{"median", c.median_ms}, {"p90", c.p90_ms}};
        }

        // Exactness on this model: the per-stage max abs error of the two paths.
        json ex            = json::object();
        ex["text_feature"] = max_abs(tb->text_feature(text), ib->text_feature(text));
        ex["denoiser_output_3rows"] =
            denoiser_error(tb->generator().model(), ib->model().denoiser(), ib->model().text_encoder().dim());
        infer::SamplingOptions o;
        o.seed = 5;
        ex["phase_params_ddim50_2pass"] =
            max_abs(tb->sample_phase_params(text, {}, o), ib->sample_phase_params(text, {}, o));
        auto q    = model::GenerateRequest::single("a person walks forward", 196, 0);
        q.threads = threads;
        auto a = gt.generate(q), b = gi.generate(q);
        ex["features_196"] = max_abs(a.features.values, b.features.values);
        double je          = 0;
        for (size_t i = 0; i < a.joints.xyz.size(); ++i)
            je = std::max(je, std::abs(a.joints.xyz[i] - b.joints.xyz[i]));
        ex["joints_196_mm"]      = je * 1000;
        cpu["exactness_max_abs"] = ex;
    }
    out["cpu"] = cpu;

    // Paper configuration: 8 x 512 (ff 1024) denoiser with random weights, written and read back.
    {
        auto c = diffusion::DiffusionConfig::paper();
        auto v = text::WordVocabulary::from_captions({"a person walks forward"}).serialize();
        torch::manual_seed(3);
        auto dm = diffusion::make_diffusion_model(c, 128, 263, v);
        dm.net->eval();
        const auto file = std::filesystem::temp_directory_path() / "pf_bench_runtime_paper.pfb";
        diffusion::write_diffusion_model(file, dm);
        auto r   = io::BundleReader::open(file);
        auto den = infer::Denoiser::read(r, "denoiser.", c, 128, c.text_dim, 263);
        std::filesystem::remove(file);
        json pj                = {{"config", "paper: d_model 512, 8 layers, 4 heads, ff 1024, 128 phases"}};
        pj["denoiser_step_ms"] = denoiser_step(dm, den, c.text_dim, reps);
        infer::NormalRng rr(2);
        std::vector<float> text_feature(c.text_dim);
        rr.fill(text_feature.data(), text_feature.size());
        auto sched = infer::ScheduleTable::make(c.schedule, c.diffusion_steps);
        infer::SamplingOptions o;
        o.steps = 50;
        diffusion::SamplerOptions so;
        so.steps = 50;
        auto t   = bench::time_it([&] { dm.sample_phase_params({"a person walks forward"}, {}, so); },
                                args.quick ? 1 : 3);
        auto i   = bench::time_it([&] { infer::sample_latent(sched, den, text_feature.data(), nullptr, o); },
                                args.quick ? 1 : 3);
        pj["ddim50_guided_s"] = pair(t.median_ms / 1000, i.median_ms / 1000);
        out["paper"]          = pj;
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
}
