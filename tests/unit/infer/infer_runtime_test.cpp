// The torch-free runtime (src/infer) on its own: the shared noise generator's stream and
// statistics, the schedule table against the golden values of the torch schedule's test, weight
// memory (alignment, sharing, the reader's errors), the packed product of the denoiser's layers
// (every kernel, any thread count), the decoder's im2col convolution against a
// direct one, and text -> joints on the bundled model (deterministic per seed, finite, seeds
// differ), one cycle decoded per periodic stretch against every row. Agreement with libtorch:
// infer_exactness_test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "infer/compute_threads.h"
#include "infer/dense_ops.h"
#include "infer/normal_rng.h"
#include "infer/packed_matrix.h"
#include "infer/pae_decoder.h"
#include "infer/phase_sampler.h"
#include "infer/weights.h"
#include "io/bundle_file.h"
#include "model/infer_backend.h"
#include "model/model_file.h"
#include "model/text_to_motion.h"

namespace phasefusion::infer {
namespace {

TEST(NormalRng, SameSeedSameStreamOtherSeedOther) {
    NormalRng a(7), b(7), c(8);
    std::vector<float> x(1000), y(1000), z(1000);
    a.fill(x.data(), x.size());
    b.fill(y.data(), y.size());
    c.fill(z.data(), z.size());
    EXPECT_EQ(x, y);
    EXPECT_NE(x, z);
}

TEST(NormalRng, IsStandardNormal) {
    NormalRng r(1);
    const int n = 200000;
    double s = 0, s2 = 0, s4 = 0;
    int beyond2 = 0;
    for (int i = 0; i < n; ++i) {
        const double v = r.next();
        s += v;
        s2 += v * v;
        s4 += v * v * v * v;
        beyond2 += std::abs(v) > 2 ? 1 : 0;
    }
    EXPECT_NEAR(s / n, 0.0, 0.01);
    EXPECT_NEAR(s2 / n, 1.0, 0.01);
    EXPECT_NEAR(s4 / n, 3.0, 0.06);                                // the Gaussian's kurtosis
    EXPECT_NEAR(static_cast<double>(beyond2) / n, 0.0455, 0.002);  // P(|z| > 2)
}

TEST(NormalRng, FirstValuesArePinned) {
    // The stream is part of the model's reproducibility (one seed, one motion, any build): a change
    // here changes every generated motion.
    NormalRng r(0);
    const uint64_t first = r.next_u64();
    EXPECT_EQ(first, 0x99EC5F36CB75F2B4ull);
}

TEST(ScheduleTable, MatchesTheGoldenCoefficients) {
    // The values tests/unit/diffusion pins for diffusion::NoiseSchedule (improved-diffusion, python3).
    auto c = ScheduleTable::make(diffusion::ScheduleKind::Cosine, 1000);
    EXPECT_NEAR(c.alphas_cumprod[0], 0.999958715775178, 1e-12);
    EXPECT_NEAR(c.alphas_cumprod[499], 0.4938435904406382, 1e-12);
    auto l = ScheduleTable::make(diffusion::ScheduleKind::Linear, 1000);
    EXPECT_NEAR(l.betas[0], 1e-4, 1e-15);
    EXPECT_NEAR(l.alphas_cumprod[999], 4.0358297653756754e-05, 1e-12);
    for (int n = 1; n < 1000; ++n) EXPECT_LT(c.alphas_cumprod[n], c.alphas_cumprod[n - 1]);
}

// The whole table against the formulas evaluated again here in long double (improved-diffusion's
// get_named_beta_schedule, betas_for_alpha_bar with max_beta 0.999, and q_posterior's coefficients),
// at every index. The double table may differ from exact only by its own rounding: 1 - alpha_bar
// near n = 0 and the cosine betas (1 - a ratio near 1) cancel about 5 digits, and the running
// product adds an ulp a step, so a relative 1e-10 is far above rounding and far below any wrong
// index, offset or formula.
TEST(ScheduleTable, EveryIndexMatchesALongDoubleComputation) {
    using LD       = long double;
    const LD kPi   = 3.141592653589793238462643383279502884L;
    auto alpha_bar = [&](LD u) {
        const LD c = std::cos((u + 0.008L) / (1 + 0.008L) * kPi / 2);
        return c * c;
    };
    double worst = 0;
    for (auto kind : {diffusion::ScheduleKind::Cosine, diffusion::ScheduleKind::Linear})
        for (int n : {1000, 100, 50}) {  // linear: fewer than 50 steps push beta past 1
            const auto t = ScheduleTable::make(kind, n);
            ASSERT_EQ(t.n_steps(), n);
            std::vector<LD> beta(n), ab(n), prev(n), var(n);
            for (int i = 0; i < n; ++i) {
                if (kind == diffusion::ScheduleKind::Linear) {
                    const LD scale = 1000.0L / n, lo = scale * 1e-4L, hi = scale * 0.02L;
                    beta[i] = lo + (hi - lo) * i / (n - 1);
                } else {
                    beta[i] = std::min(1 - alpha_bar(LD(i + 1) / n) / alpha_bar(LD(i) / n), 0.999L);
                }
            }
            LD prod = 1;
            for (int i = 0; i < n; ++i) {
                prev[i] = prod;
                prod *= 1 - beta[i];
                ab[i]  = prod;
                var[i] = beta[i] * (1 - prev[i]) / (1 - ab[i]);
            }
            auto expect_close = [&](double got, LD want, const char* name, int i) {
                if (want == 0) {  // posterior_mean_coef2[0]: 1 - alpha_bar_prev is exactly 0
                    EXPECT_EQ(got, 0.0) << name << "[" << i << "] of " << n << " steps";
                    return;
                }
                const double rel = static_cast<double>(std::abs((LD(got) - want) / want));
                worst            = std::max(worst, rel);
                EXPECT_LT(rel, 1e-10) << name << "[" << i << "] of " << n << " steps: " << got << " vs "
                                      << static_cast<double>(want);
            };
            for (int i = 0; i < n; ++i) {
                expect_close(t.betas[i], beta[i], "betas", i);
                expect_close(t.alphas_cumprod[i], ab[i], "alphas_cumprod", i);
                expect_close(t.posterior_mean_coef1[i], beta[i] * std::sqrt(prev[i]) / (1 - ab[i]),
                             "posterior_mean_coef1", i);
                expect_close(t.posterior_mean_coef2[i], (1 - prev[i]) * std::sqrt(1 - beta[i]) / (1 - ab[i]),
                             "posterior_mean_coef2", i);
                // The log variance, clipped: index 0 (variance 0) takes index 1's.
                const LD lv = std::log(i == 0 ? var[1] : var[i]);
                const double abs_err =
                    std::abs(static_cast<double>(LD(t.posterior_log_variance_clipped[i]) - lv));
                EXPECT_LT(abs_err, 1e-10 * std::max<double>(1.0, std::abs(static_cast<double>(lv))))
                    << "posterior_log_variance_clipped[" << i << "] of " << n << " steps";
            }
        }
    std::cout << "[ schedule ] worst relative error against long double: " << worst << "\n";
}

// A direct replicate-padded convolution, [C, T] channel-major as torch's Conv1d, for reference.
std::vector<double> direct_conv(const std::vector<double>& x, int in, int T, const std::vector<float>& w,
                                const std::vector<float>& b, int out, int K) {
    std::vector<double> y(static_cast<size_t>(out) * T);
    for (int o = 0; o < out; ++o)
        for (int t = 0; t < T; ++t) {
            double s = b[o];
            for (int i = 0; i < in; ++i)
                for (int j = 0; j < K; ++j) {
                    const int src = std::clamp(t + j - K / 2, 0, T - 1);
                    s += static_cast<double>(w[(static_cast<size_t>(o) * in + i) * K + j]) * x[i * T + src];
                }
            y[static_cast<size_t>(o) * T + t] = s;
        }
    return y;
}

TEST(PAEDecoder, Im2colConvolutionMatchesADirectOne) {
    // Channels 6 (3 phases, sin and cos) -> 8 -> 8 -> 8 -> 5 features, kernel 5; 300 frames span two
    // im2col blocks, so the block seam and both padded ends are covered.
    const int M = 3, C = 2 * M, H = 8, D = 5, K = 5, T = 300;
    NormalRng rng(11);
    io::BundleWriter w;
    std::vector<std::vector<float>> weights, biases;
    const int ins[4] = {C, H, H, H}, outs[4] = {H, H, H, D};
    for (int l = 0; l < 4; ++l) {
        std::vector<float> wt(static_cast<size_t>(outs[l]) * ins[l] * K), bs(outs[l]);
        for (auto& v : wt) v = 0.3f * rng.next();
        for (auto& v : bs) v = 0.1f * rng.next();
        w.add_f32("pae.decoder." + std::to_string(2 * l) + ".weight", {outs[l], ins[l], K}, wt);
        w.add_f32("pae.decoder." + std::to_string(2 * l) + ".bias", {outs[l]}, bs);
        weights.push_back(wt);
        biases.push_back(bs);
    }
    w.add_f32("pae.frequencies", {M}, std::vector<float>{1, 2, 5});
    std::vector<float> mean{0.5f, -1, 0, 2, 0.25f}, std{1, 2, 0.5f, 1, 3};
    w.add_f32("stats.motion_mean", {D}, mean);
    w.add_f32("stats.motion_std", {D}, std);
    auto r   = io::BundleReader::parse(w.serialize(), "test.pfb");
    auto dec = PAEDecoder::read(r, "pae.", "", false);
    ASSERT_EQ(dec.signal_channels(), C);

    std::vector<float> s(static_cast<size_t>(T) * C), y(static_cast<size_t>(T) * D);
    rng.fill(s.data(), s.size());
    dec.decode_signal(s.data(), T, y.data());
    std::vector<double> x(static_cast<size_t>(C) * T);
    for (int t = 0; t < T; ++t)
        for (int c = 0; c < C; ++c) x[c * T + t] = s[static_cast<size_t>(t) * C + c];
    for (int l = 0; l < 4; ++l) {
        x = direct_conv(x, ins[l], T, weights[l], biases[l], outs[l], K);
        if (l < 3)
            for (auto& v : x) v = v > 0 ? v : std::expm1(v);
    }
    double err = 0;
    for (int t = 0; t < T; ++t)
        for (int c = 0; c < D; ++c)
            err = std::max(err,
                           std::abs(y[static_cast<size_t>(t) * D + c] - (x[c * T + t] * std[c] + mean[c])));
    EXPECT_LT(err, 1e-4);
}

// Every kernel this CPU has (AVX-512, AVX2, portable), rows 1..18 (whole groups of six and of three,
// and every short last group), inputs with and without a vector tail, outputs with a short last
// panel, C accumulated onto (Linear adds the product to its bias): each against a double product.
TEST(PackedMatrix, EveryKernelMatchesADoublePrecisionProduct) {
    NormalRng rng(3);
    std::vector<std::string> kernels = {"portable"};
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) kernels.push_back("avx2");
    if (__builtin_cpu_supports("avx512f")) kernels.push_back("avx512");
    for (const auto& kernel : kernels) {
        override_packed_kernel(kernel.c_str());
        EXPECT_EQ(packed_kernel_name(), kernel);
        for (int M : {1, 2, 3, 4, 5, 6, 7, 12, 13, 18})
            for (int K : {1, 7, 64, 515})
                for (int N : {5, 32, 70}) {
                    std::vector<float> A(static_cast<size_t>(M) * K), B(static_cast<size_t>(N) * K),
                        C(static_cast<size_t>(M) * N), C0;
                    rng.fill(A.data(), A.size());
                    rng.fill(B.data(), B.size());
                    rng.fill(C.data(), C.size());
                    C0           = C;
                    const auto W = PackedMatrix::pack(B.data(), N, K);
                    ASSERT_EQ(W.at(N - 1, K - 1), B.back());
                    W.multiply_add(A.data(), M, C.data(), 0, W.n_panels());
                    for (int m = 0; m < M; ++m)
                        for (int n = 0; n < N; ++n) {
                            double want = C0[static_cast<size_t>(m) * N + n], scale = 1;
                            for (int k = 0; k < K; ++k) {
                                const double p = double(A[static_cast<size_t>(m) * K + k]) *
                                                 B[static_cast<size_t>(n) * K + k];
                                want += p;
                                scale += std::abs(p);
                            }
                            // float32 sums of K products: a few ulps of the sum of magnitudes.
                            ASSERT_NEAR(C[static_cast<size_t>(m) * N + n], want, 1e-6 * scale)
                                << kernel << " M " << m << "/" << M << " n " << n << "/" << N << " K " << K;
                        }
                }
    }
    override_packed_kernel("");
    EXPECT_THROW(override_packed_kernel("sse9"), Error);
}

// A Linear large enough to split over ComputeThreads gives the same bits on 1, 2 and 3 threads: each
// output is summed by one thread in one order.
TEST(PackedMatrix, SplitOverThreadsGivesTheSameBits) {
    NormalRng rng(5);
    const int M = 12, K = 512, N = 1536;
    std::vector<float> A(static_cast<size_t>(M) * K), B(static_cast<size_t>(N) * K), bias(N);
    rng.fill(A.data(), A.size());
    rng.fill(B.data(), B.size());
    rng.fill(bias.data(), bias.size());
    Linear l;
    l.in     = K;
    l.out    = N;
    l.weight = PackedMatrix::pack(B.data(), N, K);
    l.bias   = Weights::make(N, [&](float* b) { std::copy(bias.begin(), bias.end(), b); });
    ASSERT_GE(l.weight.bytes(), size_t{1} << 20);  // large enough to split
    std::vector<std::vector<float>> out;
    for (int threads : {1, 2, 3}) {
        ComputeThreads::set_count(threads);
        std::vector<float> y(static_cast<size_t>(M) * N);
        for (int rep = 0; rep < 20; ++rep) l.forward(A.data(), M, y.data());  // helpers asleep and awake
        out.push_back(y);
    }
    ComputeThreads::set_count(1);
    EXPECT_EQ(out[0], out[1]);
    EXPECT_EQ(out[0], out[2]);
    double e = 0;  // and it is the product
    for (int n = 0; n < N; n += 97) {
        double want = bias[n];
        for (int k = 0; k < K; ++k) want += double(A[k]) * B[static_cast<size_t>(n) * K + k];
        e = std::max(e, std::abs(want - out[1][n]));
    }
    EXPECT_LT(e, 1e-3);
}

TEST(Weights, ArraysAreAlignedSharedAndOutliveTheirBlockMates) {
    // Small arrays share blocks, large ones get their own; every one is 64-byte aligned, holds what
    // fill wrote, and stays valid while any copy lives.
    std::vector<Weights> arrays;
    for (size_t n : {size_t{1}, size_t{3}, size_t{1000}, size_t{300000}, size_t{2} << 20, size_t{17}}) {
        arrays.push_back(Weights::make(n, [&](float* out) {
            for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(i % 1000) + 0.5f;
        }));
    }
    for (const Weights& w : arrays) {
        EXPECT_EQ(reinterpret_cast<uintptr_t>(w.data()) % 64, 0u);
        for (size_t i = 0; i < w.size(); i += 997) ASSERT_EQ(w[i], static_cast<float>(i % 1000) + 0.5f);
    }
    const Weights kept = arrays[2];
    arrays.clear();
    ASSERT_EQ(kept.size(), 1000u);
    EXPECT_EQ(kept[999], 999.5f);
    EXPECT_EQ(*(kept.end() - 1), 999.5f);
    EXPECT_TRUE(Weights::make(0, [](float*) { FAIL() << "fill called for nothing"; }).empty());
}

TEST(Weights, ReadWeightsIsF32WithTheSameErrors) {
    io::BundleWriter w;
    w.add_f16("h", {2, 3}, std::vector<float>{1, 2, 3, 4, 5, 6.5f});
    w.add_f32("f", {2}, std::vector<float>{-1.25f, 8});
    w.add_bytes("u", "xyz");
    const auto r    = io::BundleReader::parse(w.serialize(), "w.pfb");
    const Weights h = read_weights(r, "h", {2, -1}), f = read_weights(r, "f", {2});
    EXPECT_EQ(std::vector<float>(h.begin(), h.end()), r.f32("h", {2, -1}));
    EXPECT_EQ(std::vector<float>(f.begin(), f.end()), r.f32("f", {2}));
    auto message = [](auto&& read) {
        try {
            read();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("nothing thrown");
    };
    for (const auto& [name, shape] : std::vector<std::pair<std::string, std::vector<int64_t>>>{
             {"h", {3, 2}}, {"u", {3}}, {"missing", {1}}}) {
        const std::string want = message([&] { (void)r.f32(name, shape); });
        EXPECT_NE(want, "nothing thrown");
        EXPECT_EQ(message([&] { (void)read_weights(r, name, shape); }), want);
    }
}

std::filesystem::path bundled_model() {
    const auto p = model::default_model_path();
    EXPECT_TRUE(std::filesystem::exists(p)) << "the bundled model is missing: " << p;
    return p;
}

TEST(InferTextToMotion, BundledModelIsDeterministicPerSeed) {
    const auto path = bundled_model();
    ASSERT_TRUE(std::filesystem::exists(path));
    auto gen  = model::TextToMotion::load(path);
    auto q    = model::GenerateRequest::single("a person walks forward", 60, 3);
    q.steps   = 10;
    q.threads = 1;
    auto a    = gen.generate(q);
    auto b    = gen.generate(q);
    ASSERT_EQ(a.joints.n_frames, 60);
    EXPECT_EQ(a.joints.xyz, b.joints.xyz);
    for (double v : a.joints.xyz) ASSERT_TRUE(std::isfinite(v));
    q.segments[0].seed = 4;
    EXPECT_NE(gen.generate(q).joints.xyz, a.joints.xyz);
}

// The torch-free backend, counting the signal rows the decoder is given (the pipeline's decode pass
// and the short decodes of a join's pose alike).
class CountingBackend : public model::GenerationBackend {
  public:
    explicit CountingBackend(std::unique_ptr<model::GenerationBackend> inner) : inner_(std::move(inner)) {}
    int n_phases() const override { return inner_->n_phases(); }
    int feature_dim() const override { return inner_->feature_dim(); }
    int signal_channels() const override { return inner_->signal_channels(); }
    int diffusion_steps() const override { return inner_->diffusion_steps(); }
    std::string text_encoder() const override { return inner_->text_encoder(); }
    const text::WordVocabulary* vocabulary() const override { return inner_->vocabulary(); }
    void set_threads(int n) const override { inner_->set_threads(n); }
    std::vector<float> text_feature(const std::string& text) const override {
        return inner_->text_feature(text);
    }
    Timing predict_timing(const std::string& text) const override { return inner_->predict_timing(text); }
    std::vector<float> sample_phase_params(const std::string& text, const std::vector<float>& raw_pose,
                                           const SamplingOptions& options) const override {
        return inner_->sample_phase_params(text, raw_pose, options);
    }
    std::vector<float> signal(const std::vector<float>& X, const std::vector<float>& k,
                              const std::vector<uint8_t>& periodic, int G, int T) const override {
        return inner_->signal(X, k, periodic, G, T);
    }
    std::vector<float> decode_signal(const std::vector<float>& signal, int G, int T) const override {
        rows_decoded += static_cast<long>(G) * T;
        return inner_->decode_signal(signal, G, T);
    }
    int receptive_radius() const override { return inner_->receptive_radius(); }

    mutable long rows_decoded = 0;

  private:
    std::unique_ptr<model::GenerationBackend> inner_;
};

// Decoding one cycle of each periodic stretch (compose/repeat_plan.h) against decoding every row,
// on the bundled model: a 98 s walk, three segments at 30 fps (interleaved sub-grids, joins), a
// loop of whole cycles. Both read the same signal; they differ only where float k at t and t + P
// rounds apart. Each must also decode fewer rows, or "once" would be "every row" by another name.
TEST(InferTextToMotion, RepeatedCyclesMatchDecodingEveryRow) {
    auto backend             = std::make_unique<CountingBackend>(model::InferBackend::load(bundled_model()));
    CountingBackend& counter = *backend;
    auto gen                 = model::TextToMotion::from_backend(std::move(backend), bundled_model());
    struct Decoded {
        model::GeneratedMotion once;
        long rows_once = 0, rows_every = 0;
    };
    auto compare = [&](model::GenerateRequest q, const char* what) -> Decoded {
        Decoded d;
        q.threads            = 1;
        q.decode_every_row   = true;
        counter.rows_decoded = 0;
        const auto every     = gen.generate(q);
        d.rows_every         = counter.rows_decoded;
        q.decode_every_row   = false;
        counter.rows_decoded = 0;
        d.once               = gen.generate(q);
        d.rows_once          = counter.rows_decoded;
        const auto& once     = d.once;
        EXPECT_EQ(once.features.values.size(), every.features.values.size()) << what;
        if (once.features.values.size() != every.features.values.size()) return d;
        double fe = 0, je = 0;
        for (size_t i = 0; i < once.features.values.size(); ++i)
            fe = std::max(fe, double(std::abs(once.features.values[i] - every.features.values[i])));
        for (size_t i = 0; i < once.joints.xyz.size(); ++i)
            je = std::max(je, std::abs(once.joints.xyz[i] - every.joints.xyz[i]));
        EXPECT_LT(fe, 1e-3) << what;
        // Metres. The root is the sum of every frame's increment: 98 s of walking drifts 2.5 mm
        // (float k near 50 cycles is 4e-6 coarse on the every-row side).
        EXPECT_LT(je, 5e-3) << what;
        EXPECT_LT(d.rows_once, d.rows_every) << what;
        std::cout << "[ repeats ] " << what << ": " << d.rows_once << " of " << d.rows_every
                  << " rows decoded\n";
        return d;
    };
    auto walk     = model::GenerateRequest::single("a person walks forward", 1960, 2);
    const auto d  = compare(walk, "1960 frames");
    const auto& w = d.once;
    // About 54 cycles of 36 frames: one is decoded (and its neighbours' edges), not all of them.
    EXPECT_LT(d.rows_once * 5, d.rows_every) << d.rows_once << " of " << d.rows_every;
    // The stretch does repeat: a pose two cycles apart is the same, bit for bit, in the middle.
    const int P = static_cast<int>(w.segments[0].grid.period);
    ASSERT_EQ(P, w.segments[0].grid.period);
    for (int c = 4; c < w.features.dim; ++c)  // past the root's increments, which are integrated
        EXPECT_EQ(w.features.values[static_cast<size_t>(900) * w.features.dim + c],
                  w.features.values[static_cast<size_t>(900 + 2 * P) * w.features.dim + c]);

    auto three = model::GenerateRequest::single("a person walks forward", 300, 5);
    three.fps  = 30;
    for (const char* text : {"a person runs forward", "a person waves the right hand"}) {
        auto s     = three.segments[0];
        s.text     = text;
        s.n_frames = 400;
        three.segments.push_back(s);
    }
    compare(three, "three segments at 30 fps");
    // A loop's period is its length over its cycles: 800 frames of a 40-frame period at 20 fps are
    // 20 whole cycles of 40 whole rows, so its cycles repeat row for row.
    auto loop    = model::GenerateRequest::single("a person walks forward", 800, 7);
    loop.loop    = true;
    loop.period  = 40;
    const auto l = compare(loop, "a loop");
    EXPECT_EQ(l.once.loop_cycles, 20);
    EXPECT_EQ(l.once.segments[0].grid.period, 40.0);
    EXPECT_LT(l.rows_once * 3, l.rows_every) << l.rows_once << " of " << l.rows_every;
}

}  // namespace
}  // namespace phasefusion::infer
