#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace phasefusion::eval {

// The text-to-motion metrics of Guo et al. 2022 (R-precision, MM-Dist, FID, Diversity,
// MultiModality) as EricGuo5513/text-to-motion utils/metrics.py computes them and
// final_evaluations.py calls them (MDM's copy is the same code). Torch-free and pure: no state,
// safe from any thread.
//
// "As the reference" includes its arithmetic: the evaluator's embeddings are float32, and NumPy
// then computes distances, norms and means in float32 (golden README quirks M1, M4, M6) while the
// covariances and FID are float64. Sums that NumPy reduces along a contiguous axis use its pairwise
// summation, so results usually agree bit for bit; matrix products (BLAS sgemm/sdot, whose order
// is not specified) are summed in double and rounded once to float32, within a few float32 ulps of
// the reference.
//
// Matrices are row-major spans with their sizes passed beside them. Bad arguments (sizes that do
// not match the span, an index out of range, too few rows) throw Error{BadInput} naming the
// argument in where().field.

// euclidean_distance_matrix(a, b) in the expanded form sqrt(-2 a.b + |a|^2 + |b|^2), float32
// throughout and not clamped: for (almost) equal rows the radicand can round below zero and the
// entry is NaN, as in the reference (M1). a: [n_a, dim], b: [n_b, dim] -> [n_a, n_b].
std::vector<float> euclidean_distance_matrix(std::span<const float> a, size_t n_a, std::span<const float> b,
                                             size_t n_b, size_t dim);

// calculate_top_k(argsort(dist, axis=1), top_k).sum(0) for a square [n, n] distance matrix whose
// ground-truth match of row i is column i: counts[k] = rows whose match is among the first k + 1
// of the row's ascending order. Ties: the order is stable (the lower column index first) and NaN
// sorts after every number, as np.argsort puts NaN last. np.argsort's default quicksort is not
// stable, so a tie that it happens to break the other way is the one place this can differ (none
// occur in the golden data, M3). Needs 1 <= top_k <= n. -> [top_k]
std::vector<int64_t> top_k_counts(std::span<const float> dist, size_t n, size_t top_k);

struct MatchingScore {
    std::vector<int64_t> top_k_counts;  // [top_k] summed over batches
    std::vector<double> r_precision;    // [top_k] top_k_counts / n_rows_used
    double mm_dist = 0;                 // sum over batches of trace(dist) / n_rows_used (M2)
    std::vector<float> batch_traces;    // [n_batches] trace of each batch's float32 distance matrix
    size_t n_rows_used = 0;             // n_batches * batch_size: the remainder is dropped
};

// R-precision and MM-Dist by the protocol of final_evaluations.evaluate_matching_score: rows
// [b * batch_size, (b + 1) * batch_size) form batch b, a last partial batch is dropped (the
// DataLoader's drop_last, M3), each batch's text-motion distance matrix gives its top-k counts and
// its trace. The trace is float32 (ndarray.trace) but the running sum starts from Python's int 0,
// which makes it float64. text, motion: [n_rows, dim], row i of each a matching pair. Needs
// n_rows >= batch_size and 1 <= top_k <= batch_size. The protocol's values are 32 and 3.
MatchingScore matching_score(std::span<const float> text, std::span<const float> motion, size_t n_rows,
                             size_t dim, size_t batch_size = 32, size_t top_k = 3);

struct ActivationStatistics {
    size_t dim = 0;
    std::vector<float> mean;  // [dim] np.mean(axis=0) of float32 input is float32 (M4)
    std::vector<double> cov;  // [dim, dim] np.cov(rowvar=False): float64, ddof = 1
};

// calculate_activation_statistics. x: [n, dim] with n >= 2 (ddof = 1 needs two rows).
ActivationStatistics activation_statistics(std::span<const float> x, size_t n, size_t dim);

struct FrechetDistance {
    double fid                = 0;  // diff_dot_diff + trace_cov1 + trace_cov2 - 2 * trace_sqrt_product
    float diff_dot_diff       = 0;  // |mean1 - mean2|^2, float32 as the reference's diff.dot(diff)
    double trace_cov1         = 0;
    double trace_cov2         = 0;
    double trace_sqrt_product = 0;  // tr(sqrtm(cov1 cov2))
};

// calculate_frechet_distance(mu1, sigma1, mu2, sigma2); the evaluation passes the real (ground
// truth) statistics first. tr(sqrtm(cov1 cov2)) comes from eigenvalues instead of scipy's Schur
// sqrtm: see trace_sqrt_product. The reference keeps the real part of a complex sqrtm and raises
// ValueError when its diagonal's imaginary part exceeds 1e-3; the eigenvalue form is real by
// construction and has no such failure, so it returns a value where the reference might raise.
// Both statistics must have the same dim >= 1 and finite covariances.
FrechetDistance frechet_distance(const ActivationStatistics& real, const ActivationStatistics& generated);

// tr(sqrtm(a b)) for symmetric positive semi-definite a, b [n, n] (covariances). a b is similar to
// the symmetric PSD matrix r b r with r = a^(1/2), so its eigenvalues are real and >= 0, and the
// trace of the principal square root is the sum of their square roots. Eigenvalues of a and of
// r b r that round below zero are clipped to 0 (they are rounding noise of size eps * |a|). The
// noise left on the zero eigenvalues of a singular product passes through the square root, so a
// rank-deficient case (fewer samples than dimensions) carries an error near sqrt(eps) |a| per zero
// eigenvalue: 2e-7 relative on the golden 300 x 512 case, as scipy's sqrtm has its own.
// Double precision, single-threaded; about 0.5 s for n = 512 on one core here. Symmetry is
// assumed: only the lower triangles are read.
double trace_sqrt_product(std::span<const double> a, std::span<const double> b, size_t n);

struct SymmetricEigen {
    std::vector<double> values;   // [n] ascending
    std::vector<double> vectors;  // [n, n] row k is the unit eigenvector of values[k]; empty if not asked
};

// Eigenvalues (and optionally eigenvectors) of a symmetric matrix [n, n]: Householder reduction to
// tridiagonal form, then the implicit QL algorithm with Wilkinson shifts. Only the lower triangle
// is read. Accuracy is absolute, about n * eps * |a|, as for LAPACK's dsyev. Entries must be finite.
SymmetricEigen symmetric_eigen(std::span<const double> a, size_t n, bool want_vectors);

// calculate_diversity with its two index sets given (the reference draws them with
// np.random.choice(n, k, replace=False) twice, independently, so first[i] == second[i] can happen
// and adds a distance 0, M6): the float32 mean over i of |x[first[i]] - x[second[i]]|.
// x: [n, dim]; first, second: [k] with the same k >= 1, entries in [0, n). The reference asserts
// n > diversity_times; that is the caller's to check.
float diversity(std::span<const float> x, size_t n, size_t dim, std::span<const int64_t> first,
                std::span<const int64_t> second);

// calculate_multimodality with its index sets given (one pair of sets shared by every text): the
// float32 mean over texts t and pairs i of |x[t, first[i]] - x[t, second[i]]|.
// x: [n_texts, n_repeats, dim]; first, second: [k], k >= 1, entries in [0, n_repeats).
float multimodality(std::span<const float> x, size_t n_texts, size_t n_repeats, size_t dim,
                    std::span<const int64_t> first, std::span<const int64_t> second);

}  // namespace phasefusion::eval
