// The Guo et al. 2022 metrics against ../shared/golden/metrics.json (every case) and against values
// known in closed form.
//
// Tolerances, from the golden README section 3: R-precision counts exact; distance matrices abs
// 1e-5; MM-Dist, Diversity and MultiModality rel 1e-6; FID rel 1e-5 (the reference's scipy sqrtm
// and our eigenvalue form differ by about 1e-7 relative) and |FID| < 1e-8 for identical inputs;
// covariance traces rel 1e-9 (float64 sums of the same numbers). Hand-computed cases use 1e-12
// relative in double and exact equality where every operation is exact in float32.
#include "eval/text_motion_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/npy.h"
#include "support/shared_data.h"

namespace phasefusion::eval {
namespace {

using nlohmann::json;

const std::string kGolden = "golden/";

double rel_error(double got, double want) {
    return std::abs(got - want) / std::max(std::abs(want), 1e-300);
}

// The largest relative error seen by a test, printed at its end for the report.
class MaxError {
  public:
    explicit MaxError(std::string what) : what_(std::move(what)) {}
    ~MaxError() { std::printf("[ max rel ] %s: %.3g\n", what_.c_str(), max_); }
    double check(double got, double want) { return note(rel_error(got, want)); }
    double note(double e) {
        max_ = std::max(max_, e);
        return e;
    }

  private:
    std::string what_;
    double max_ = 0;
};

json golden_cases() {
    const auto path = test::shared_path(kGolden + "metrics.json");
    return json::parse(read_file(path));
}

struct Array {
    std::vector<size_t> shape;
    std::vector<float> f32;
    std::vector<int64_t> i64;
};

Array load(const std::string& relative) {
    const io::NpyArray a = io::read_npy(test::shared_path(kGolden + relative));
    Array out;
    out.shape = a.shape;
    if (a.dtype == io::NpyDType::Int64 || a.dtype == io::NpyDType::Int32) {
        for (double v : a.values) out.i64.push_back(static_cast<int64_t>(v));
    } else {
        EXPECT_EQ(a.dtype, io::NpyDType::Float32) << relative;
        for (double v : a.values) out.f32.push_back(static_cast<float>(v));
    }
    return out;
}

std::string bad_field(const std::function<void()>& call) {
    try {
        call();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        return e.where().field;
    }
    return "no error";
}

// ---------------------------------------------------------------------------------------------
// Hand-computed values

TEST(EuclideanDistanceMatrix, TwoByTwoIsExact) {
    // Every product and sum is an integer below 2^24, so float32 gives the exact distances.
    const std::vector<float> a = {0, 0, 3, 4}, b = {0, 0, 6, 8};
    const std::vector<float> d = euclidean_distance_matrix(a, 2, b, 2, 2);
    ASSERT_EQ(d.size(), 4u);
    EXPECT_EQ(d[0], 0.0f);   // |(0,0) - (0,0)|
    EXPECT_EQ(d[1], 10.0f);  // |(0,0) - (6,8)|
    EXPECT_EQ(d[2], 5.0f);   // |(3,4) - (0,0)|
    EXPECT_EQ(d[3], 5.0f);   // sqrt(-2 * 50 + 25 + 100)
}

TEST(EuclideanDistanceMatrix, RectangularShapesAndErrors) {
    const std::vector<float> a = {1, 0, 0, 0, 1, 0, 0, 0, 1}, b = {0, 0, 0, 2, 0, 0};
    const std::vector<float> d = euclidean_distance_matrix(a, 3, b, 2, 3);  // [3, 2]
    ASSERT_EQ(d.size(), 6u);
    EXPECT_EQ(d[0], 1.0f);
    EXPECT_EQ(d[1], 1.0f);
    EXPECT_EQ(d[3], std::sqrt(5.0f));
    EXPECT_EQ(bad_field([&] { euclidean_distance_matrix(a, 3, b, 3, 3); }), "matrix2");
    EXPECT_EQ(bad_field([&] { euclidean_distance_matrix(a, 3, b, 2, 0); }), "matrix1");
}

TEST(TopKCounts, StableTiesAndNaNLast) {
    const float nan = std::nanf("");
    // Row 0: the match (1) ties with column 1 after it and loses to column 2: position 1.
    // Row 1: the match ties with column 0 before it: position 1.
    // Row 2: the match is NaN: after the number and after the NaN of column 0: position 2.
    const std::vector<float> d = {1, 1, 0, 1, 1, 2, nan, 0, nan};
    EXPECT_EQ(top_k_counts(d, 3, 3), (std::vector<int64_t>{0, 2, 3}));
    EXPECT_EQ(top_k_counts(d, 3, 1), (std::vector<int64_t>{0}));
    EXPECT_EQ(bad_field([&] { top_k_counts(d, 3, 4); }), "top_k");
    EXPECT_EQ(bad_field([&] { top_k_counts(d, 2, 1); }), "dist");
}

TEST(MatchingScore, DropsThePartialBatchAndAveragesTraces) {
    // 5 rows of batch 2: rows 0-3 count, row 4 is dropped. Text row i = motion row i + (0.5, 0),
    // far from the others, so every match is first and each trace is 2 * 0.5.
    std::vector<float> text, motion;
    for (int i = 0; i < 5; ++i) {
        motion.insert(motion.end(), {10.0f * static_cast<float>(i), 0.0f});
        text.insert(text.end(), {10.0f * static_cast<float>(i) + 0.5f, 0.0f});
    }
    const MatchingScore m = matching_score(text, motion, 5, 2, 2, 2);
    EXPECT_EQ(m.n_rows_used, 4u);
    EXPECT_EQ(m.top_k_counts, (std::vector<int64_t>{4, 4}));
    EXPECT_EQ(m.r_precision, (std::vector<double>{1.0, 1.0}));
    ASSERT_EQ(m.batch_traces.size(), 2u);
    EXPECT_EQ(m.batch_traces[0], 1.0f);
    EXPECT_EQ(m.mm_dist, 0.5);
    EXPECT_EQ(bad_field([&] { matching_score(text, motion, 5, 2, 6, 2); }), "batch_size");
    EXPECT_EQ(bad_field([&] { matching_score(text, motion, 5, 2, 2, 3); }), "top_k");
}

TEST(SymmetricEigen, SecondDifferenceMatrixHasCosineEigenvalues) {
    // tridiag(-1, 2, -1) of size n: lambda_k = 2 - 2 cos(k pi / (n + 1)), k = 1..n.
    const size_t n = 40;
    std::vector<double> a(n * n, 0.0);
    for (size_t i = 0; i < n; ++i) {
        a[i * n + i] = 2;
        if (i > 0) a[i * n + i - 1] = a[(i - 1) * n + i] = -1;
    }
    const SymmetricEigen e = symmetric_eigen(a, n, true);
    ASSERT_EQ(e.values.size(), n);
    for (size_t k = 0; k < n; ++k)
        EXPECT_NEAR(e.values[k], 2 - 2 * std::cos(static_cast<double>(k + 1) * M_PI / (n + 1)), 1e-13) << k;
    // A v = lambda v and |v| = 1 for every returned vector.
    for (size_t k = 0; k < n; ++k) {
        const double* v = &e.vectors[k * n];
        double norm2    = 0;
        for (size_t i = 0; i < n; ++i) {
            double av = 0;
            for (size_t j = 0; j < n; ++j) av += a[i * n + j] * v[j];
            EXPECT_NEAR(av, e.values[k] * v[i], 1e-13) << k << " " << i;
            norm2 += v[i] * v[i];
        }
        EXPECT_NEAR(norm2, 1.0, 1e-13) << k;
    }
}

TEST(SymmetricEigen, DenseMatrixWithKnownSpectrumIsReconstructed) {
    // a = H diag(lambda) H with the reflection H = I - 2 u u^T / u.u: a dense symmetric matrix whose
    // eigenvalues are lambda, including a repeated one, a zero and a negative one.
    const size_t n                   = 6;
    const std::vector<double> lambda = {-3, 0, 0.5, 2, 2, 7};
    const std::vector<double> u      = {1, -2, 0.5, 3, -1, 2};
    double uu                        = 0;
    for (double x : u) uu += x * x;
    std::vector<double> h(n * n);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j) h[i * n + j] = (i == j ? 1.0 : 0.0) - 2 * u[i] * u[j] / uu;
    std::vector<double> a(n * n, 0.0);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j)
            for (size_t k = 0; k < n; ++k) a[i * n + j] += h[i * n + k] * lambda[k] * h[j * n + k];
    const SymmetricEigen e = symmetric_eigen(a, n, true);
    for (size_t k = 0; k < n; ++k) EXPECT_NEAR(e.values[k], lambda[k], 1e-13) << k;
    // V^T diag V = a, and V V^T = I.
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j) {
            double rebuilt = 0, identity = 0;
            for (size_t k = 0; k < n; ++k) {
                rebuilt += e.vectors[k * n + i] * e.values[k] * e.vectors[k * n + j];
                identity += e.vectors[i * n + k] * e.vectors[j * n + k];
            }
            EXPECT_NEAR(rebuilt, a[i * n + j], 1e-13) << i << " " << j;
            EXPECT_NEAR(identity, i == j ? 1.0 : 0.0, 1e-14) << i << " " << j;
        }
    const SymmetricEigen values_only = symmetric_eigen(a, n, false);
    EXPECT_TRUE(values_only.vectors.empty());
    for (size_t k = 0; k < n; ++k) EXPECT_NEAR(values_only.values[k], lambda[k], 1e-13) << k;
}

TEST(SymmetricEigen, RankDeficientCovarianceConvergesWithAZeroBlock) {
    // The covariance of 12 rows in 90 columns has rank 11: 79 eigenvalues are zero up to rounding.
    // Their block's couplings stay at the rounding noise eps |a|, which a test relative to the
    // (near-zero) diagonal alone never accepts; a regression of that stops with "did not converge".
    const size_t n_rows = 12, dim = 90;
    std::vector<float> x(n_rows * dim);
    uint32_t state = 12345;
    for (float& v : x) {
        state = state * 1664525u + 1013904223u;  // a fixed LCG: the same matrix on every platform
        v     = static_cast<float>(state >> 8) / static_cast<float>(1u << 24) - 0.5f;
    }
    const ActivationStatistics s = activation_statistics(x, n_rows, dim);
    const SymmetricEigen e       = symmetric_eigen(s.cov, dim, true);
    const double top             = e.values.back();
    size_t n_zero                = 0;
    for (double lambda : e.values) n_zero += std::abs(lambda) < 1e-13 * top ? 1 : 0;
    EXPECT_EQ(n_zero, dim - (n_rows - 1));
    double worst = 0;  // max |a v - lambda v| over all pairs, relative to the largest eigenvalue
    for (size_t k = 0; k < dim; ++k)
        for (size_t i = 0; i < dim; ++i) {
            double av = 0;
            for (size_t j = 0; j < dim; ++j) av += s.cov[i * dim + j] * e.vectors[k * dim + j];
            worst = std::max(worst, std::abs(av - e.values[k] * e.vectors[k * dim + i]) / top);
        }
    EXPECT_LT(worst, 1e-13);
    // tr sqrtm(a a) = tr a for PSD a. The 79 zero eigenvalues of r a r come out as rounding noise of
    // about eps |a|^2, and their square roots, about 1.5e-8 |a| each, add up to a relative 2e-8
    // here: the floor of any square-root method on a singular product (scipy's sqrtm included).
    double trace = 0;
    for (size_t i = 0; i < dim; ++i) trace += s.cov[i * dim + i];
    EXPECT_LT(rel_error(trace_sqrt_product(s.cov, s.cov, dim), trace), 1e-7);
}

TEST(SymmetricEigen, TinyAndDegenerateSizes) {
    EXPECT_EQ(symmetric_eigen(std::vector<double>{4.5}, 1, true).values, (std::vector<double>{4.5}));
    const SymmetricEigen two = symmetric_eigen(std::vector<double>{2, 1, 1, 2}, 2, false);  // 1 and 3
    EXPECT_NEAR(two.values[0], 1.0, 1e-15);
    EXPECT_NEAR(two.values[1], 3.0, 1e-15);
    const SymmetricEigen zero = symmetric_eigen(std::vector<double>(9, 0.0), 3, true);
    EXPECT_EQ(zero.values, (std::vector<double>{0, 0, 0}));
    std::vector<double> bad = {1, 0, std::nan(""), 1};
    EXPECT_EQ(bad_field([&] { symmetric_eigen(bad, 2, false); }), "matrix");
}

TEST(FrechetDistance, OneDimensionalGaussians) {
    // (m1 - m2)^2 + (s1 - s2)^2 for N(1.5, 3^2) against N(-0.5, 1^2): 4 + 4.
    const ActivationStatistics real{1, {1.5f}, {9.0}}, generated{1, {-0.5f}, {1.0}};
    const FrechetDistance f = frechet_distance(real, generated);
    EXPECT_EQ(f.diff_dot_diff, 4.0f);
    EXPECT_NEAR(f.trace_sqrt_product, 3.0, 1e-14);
    EXPECT_NEAR(f.fid, 8.0, 1e-13);
}

TEST(FrechetDistance, NonCommutingTwoByTwoMatchesClosedForm) {
    // For 2x2 M with real non-negative eigenvalues, tr sqrt(M) = sqrt(tr M + 2 sqrt(det M)).
    const std::vector<double> a = {2, 0.7, 0.7, 1}, b = {0.5, -0.2, -0.2, 3};
    const double tr_ab = a[0] * b[0] + a[1] * b[2] + a[2] * b[1] + a[3] * b[3];
    const double det   = (a[0] * a[3] - a[1] * a[2]) * (b[0] * b[3] - b[1] * b[2]);
    const double want  = std::sqrt(tr_ab + 2 * std::sqrt(det));
    EXPECT_LT(rel_error(trace_sqrt_product(a, b, 2), want), 1e-14);
    // A rank-1 a: one eigenvalue of a b is 0, the other tr(a b).
    const std::vector<double> rank1 = {1, 2, 2, 4};
    const double tr_rank1_b         = 1 * 0.5 + 2 * -0.2 + 2 * -0.2 + 4 * 3;
    EXPECT_LT(rel_error(trace_sqrt_product(rank1, b, 2), std::sqrt(tr_rank1_b)), 1e-14);
    EXPECT_EQ(bad_field([&] { trace_sqrt_product(a, b, 3); }), "sigma1");
}

TEST(ActivationStatistics, MeanAndUnbiasedCovariance) {
    // Rows (1, 2), (3, 6), (5, 4): mean (3, 4); deviations (-2,-2), (0,2), (2,0); cov = [[4, 2], [2, 4]].
    const std::vector<float> x   = {1, 2, 3, 6, 5, 4};
    const ActivationStatistics s = activation_statistics(x, 3, 2);
    EXPECT_EQ(s.mean, (std::vector<float>{3, 4}));
    EXPECT_EQ(s.cov, (std::vector<double>{4, 2, 2, 4}));
    EXPECT_EQ(bad_field([&] { activation_statistics(x, 1, 6); }), "activations");
}

TEST(Diversity, HandComputedPairsIncludingSelfPairs) {
    // Rows (0,0), (3,4), (6,8): pairs (0,1) = 5, (2,0) = 10, (1,1) = 0 (the same index twice).
    const std::vector<float> x = {0, 0, 3, 4, 6, 8};
    EXPECT_EQ(diversity(x, 3, 2, std::vector<int64_t>{0, 2, 1}, std::vector<int64_t>{1, 0, 1}), 5.0f);
    EXPECT_EQ(bad_field([&] {
                  diversity(x, 3, 2, std::vector<int64_t>{0, 3}, std::vector<int64_t>{1, 0});
              }),
              "first");
    EXPECT_EQ(bad_field([&] {
                  diversity(x, 3, 2, std::vector<int64_t>{0, 1}, std::vector<int64_t>{1});
              }),
              "second");
}

TEST(MultiModality, SharedIndicesOverTexts) {
    // Two texts of three repeats in 1-D: text 0 = (0, 1, 3), text 1 = (0, 2, 6); pairs (0,2), (1,0):
    // distances 3, 1 and 6, 2: mean 3.
    const std::vector<float> x = {0, 1, 3, 0, 2, 6};
    EXPECT_EQ(multimodality(x, 2, 3, 1, std::vector<int64_t>{0, 1}, std::vector<int64_t>{2, 0}), 3.0f);
    EXPECT_EQ(
        bad_field([&] { multimodality(x, 2, 3, 1, std::vector<int64_t>{0}, std::vector<int64_t>{-1}); }),
        "second");
    EXPECT_EQ(bad_field([&] { multimodality(x, 2, 2, 1, std::vector<int64_t>{0}, std::vector<int64_t>{1}); }),
              "activation");
}

// ---------------------------------------------------------------------------------------------
// Golden cases

TEST(TextMotionMetricsGolden, RPrecisionAndMMDist) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json c       = golden_cases().at("rprecision_mmdist");
    const Array text   = load(c["inputs"]["text_embeddings"]);
    const Array motion = load(c["inputs"]["motion_embeddings"]);
    ASSERT_EQ(text.shape, (std::vector<size_t>{256, 512}));
    ASSERT_EQ(motion.shape, text.shape);
    const MatchingScore m = matching_score(text.f32, motion.f32, 256, 512, c["batch_size"], c["top_k"]);
    EXPECT_EQ(m.top_k_counts, c["top_k_counts"].get<std::vector<int64_t>>());
    EXPECT_EQ(m.r_precision, c["R_precision_top1_top2_top3"].get<std::vector<double>>());
    MaxError mm("MM-Dist and per-batch traces (rprecision_mmdist)");
    EXPECT_LT(mm.check(m.mm_dist, c["MM_Dist_matching_score"]), 1e-6) << m.mm_dist;
    ASSERT_EQ(m.batch_traces.size(), c["per_batch"].size());
    for (size_t b = 0; b < m.batch_traces.size(); ++b) {
        EXPECT_LT(mm.check(m.batch_traces[b], c["per_batch"][b]["trace"]), 1e-6) << "batch " << b;
        // Each batch's counts on its own, through the public pieces.
        const size_t offset = b * 32 * 512;
        const auto dist     = euclidean_distance_matrix(std::span(text.f32).subspan(offset, 32 * 512), 32,
                                                        std::span(motion.f32).subspan(offset, 32 * 512), 32, 512);
        EXPECT_EQ(top_k_counts(dist, 32, 3), c["per_batch"][b]["top_k_counts"].get<std::vector<int64_t>>())
            << "batch " << b;
    }
    // calculate_R_precision(first 64 rows, top 3, sum_all=True): one 64 x 64 matrix.
    const auto dist64 = euclidean_distance_matrix(std::span(text.f32).first(64 * 512), 64,
                                                  std::span(motion.f32).first(64 * 512), 64, 512);
    EXPECT_EQ(top_k_counts(dist64, 64, 3),
              c["calculate_R_precision_first64_rows_sum_all"].get<std::vector<int64_t>>());
}

TEST(TextMotionMetricsGolden, DistanceMatricesWithinAbs1e5) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json c       = golden_cases().at("rprecision_mmdist");
    const Array text   = load(c["inputs"]["text_embeddings"]);
    const Array motion = load(c["inputs"]["motion_embeddings"]);
    const Array want   = load(c["dist_matrices"]);
    ASSERT_EQ(want.shape, (std::vector<size_t>{8, 32, 32}));
    double max_abs = 0;
    for (size_t b = 0; b < 8; ++b) {
        const size_t offset = b * 32 * 512;
        const auto dist     = euclidean_distance_matrix(std::span(text.f32).subspan(offset, 32 * 512), 32,
                                                        std::span(motion.f32).subspan(offset, 32 * 512), 32, 512);
        for (size_t i = 0; i < 32 * 32; ++i) {
            const float w = want.f32[b * 1024 + i];
            ASSERT_EQ(std::isnan(dist[i]), std::isnan(w))
                << "batch " << b << " [" << i / 32 << ", " << i % 32 << "]";
            if (std::isnan(w)) continue;
            const double e = std::abs(static_cast<double>(dist[i]) - w);
            max_abs        = std::max(max_abs, e);
            EXPECT_LT(e, 1e-5) << "batch " << b << " [" << i / 32 << ", " << i % 32 << "]: " << dist[i]
                               << " vs " << w;
        }
    }
    std::printf("[ max abs ] distance matrices: %.3g\n", max_abs);
}

TEST(TextMotionMetricsGolden, FrechetDistanceEveryCase) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json cases = golden_cases();
    MaxError fid_error("FID (fid_* cases other than fid_identical)");
    MaxError part_error("diff_dot_diff, covariance traces and tr sqrtm (fid_*)");
    int n_cases = 0;
    for (const auto& [name, c] : cases.items()) {
        if (name.rfind("fid_", 0) != 0) continue;
        ++n_cases;
        const Array real = load(c["inputs"]["real_activations"]);
        const Array gen  = load(c["inputs"]["generated_activations"]);
        ASSERT_EQ(real.shape.size(), 2u) << name;
        const auto stats_real   = activation_statistics(real.f32, real.shape[0], real.shape[1]);
        const auto stats_gen    = activation_statistics(gen.f32, gen.shape[0], gen.shape[1]);
        const FrechetDistance f = frechet_distance(stats_real, stats_gen);
        const double want       = c["FID"];
        std::printf(
            "[ fid     ] %s: FID %.17g vs %.17g (rel %.3g); rel diff_dot_diff %.3g, tr cov %.3g %.3g, tr "
            "sqrtm %.3g\n",
            name.c_str(), f.fid, want, rel_error(f.fid, want), rel_error(f.diff_dot_diff, c["diff_dot_diff"]),
            rel_error(f.trace_cov1, c["trace_cov_real"]), rel_error(f.trace_cov2, c["trace_cov_gen"]),
            rel_error(f.trace_sqrt_product, c["trace_sqrtm_covmean_real_part"]));
        if (name == "fid_identical") {
            EXPECT_LT(std::abs(f.fid), 1e-8) << name;
        } else {
            EXPECT_LT(fid_error.check(f.fid, want), 1e-5) << name << ": " << f.fid << " vs " << want;
            EXPECT_LT(part_error.check(f.diff_dot_diff, c["diff_dot_diff"]), 1e-6) << name;
        }
        EXPECT_LT(part_error.check(f.trace_cov1, c["trace_cov_real"]), 1e-9) << name;
        EXPECT_LT(part_error.check(f.trace_cov2, c["trace_cov_gen"]), 1e-9) << name;
        EXPECT_LT(part_error.check(f.trace_sqrt_product, c["trace_sqrtm_covmean_real_part"]), 1e-6) << name;
    }
    EXPECT_EQ(n_cases, 4);
}

TEST(TextMotionMetricsGolden, StatisticsOfTheWellConditionedCase) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json c = golden_cases().at("fid_wellconditioned");
    MaxError err(
        "mean (float32, rel to max(1, |mu|)) and covariance (rel to max |cov|), fid_wellconditioned");
    for (const char* side : {"real", "gen"}) {
        const std::string input = side == std::string("real") ? "real_activations" : "generated_activations";
        const Array x           = load(c["inputs"][input]);
        const auto s            = activation_statistics(x.f32, x.shape[0], x.shape[1]);
        const Array mu          = load(c["statistics"][std::string("mu_") + side]);
        const io::NpyArray cov  = io::read_npy(
             test::shared_path(kGolden + c["statistics"][std::string("cov_") + side].get<std::string>()));
        ASSERT_EQ(mu.f32.size(), s.mean.size());
        ASSERT_EQ(cov.values.size(), s.cov.size());
        double cov_scale = 0;
        for (double v : cov.values) cov_scale = std::max(cov_scale, std::abs(v));
        for (size_t k = 0; k < s.mean.size(); ++k)
            EXPECT_LT(err.note(std::abs(s.mean[k] - mu.f32[k]) / std::max(1.0f, std::abs(mu.f32[k]))), 1e-6)
                << side << " mean " << k;
        double max_cov = 0;
        for (size_t k = 0; k < s.cov.size(); ++k)
            max_cov = std::max(max_cov, std::abs(s.cov[k] - cov.values[k]) / cov_scale);
        EXPECT_LT(err.note(max_cov), 1e-12) << side << " covariance, relative to its largest entry";
    }
}

TEST(TextMotionMetricsGolden, DiversityEveryRun) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json c  = golden_cases().at("diversity");
    const Array x = load(c["inputs"]["activations"]);
    MaxError err("diversity");
    ASSERT_EQ(x.shape.size(), 2u);
    for (const auto& run : c["runs"]) {
        const Array first  = load(run["first_indices"]);
        const Array second = load(run["second_indices"]);
        ASSERT_EQ(first.i64.size(), c["diversity_times"].get<size_t>());
        const float got   = diversity(x.f32, x.shape[0], x.shape[1], first.i64, second.i64);
        const double want = run["diversity"];
        std::printf("[ div     ] seed %d: %.9g vs %.9g\n", run["np_random_seed"].get<int>(), got, want);
        EXPECT_LT(err.check(got, want), 1e-6) << "seed " << run["np_random_seed"];
        int64_t equal = 0;
        for (size_t i = 0; i < first.i64.size(); ++i) equal += first.i64[i] == second.i64[i];
        EXPECT_EQ(equal, run["num_equal_index_pairs"].get<int64_t>());
    }
}

TEST(TextMotionMetricsGolden, MultiModalityEveryRun) {
    ASSERT_TRUE(test::has_shared(kGolden + "metrics.json"));
    const json c  = golden_cases().at("multimodality");
    const Array x = load(c["inputs"]["activations"]);
    MaxError err("multimodality");
    ASSERT_EQ(x.shape.size(), 3u);
    for (const auto& run : c["runs"]) {
        const auto first  = run["first_dices"].get<std::vector<int64_t>>();
        const auto second = run["second_dices"].get<std::vector<int64_t>>();
        const float got   = multimodality(x.f32, x.shape[0], x.shape[1], x.shape[2], first, second);
        const double want = run["multimodality"];
        std::printf("[ mm      ] seed %d: %.9g vs %.9g\n", run["np_random_seed"].get<int>(), got, want);
        EXPECT_LT(err.check(got, want), 1e-6) << "seed " << run["np_random_seed"];
    }
}

}  // namespace
}  // namespace phasefusion::eval
