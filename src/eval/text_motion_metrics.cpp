#include "eval/text_motion_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"

namespace phasefusion::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Where arg(const char* name) {
    return Where{"", 0, name};
}

void check_matrix(std::span<const float> m, size_t n_rows, size_t n_cols, const char* name) {
    PF_EXPECT_INPUT(n_rows >= 1 && n_cols >= 1, arg(name),
                    "needs at least one row and one column, got [{}, {}]", n_rows, n_cols);
    PF_EXPECT_INPUT(m.size() == n_rows * n_cols, arg(name), "holds {} values, expected [{}, {}]", m.size(),
                    n_rows, n_cols);
}

void check_indices(std::span<const int64_t> first, std::span<const int64_t> second, size_t n) {
    PF_EXPECT_INPUT(!first.empty(), arg("first"), "needs at least one index");
    PF_EXPECT_INPUT(first.size() == second.size(), arg("second"), "has {} indices but first has {}",
                    second.size(), first.size());
    for (const auto& [set, name] : {std::pair{first, "first"}, std::pair{second, "second"}})
        for (size_t i = 0; i < set.size(); ++i)
            PF_EXPECT_INPUT(set[i] >= 0 && static_cast<uint64_t>(set[i]) < n, arg(name),
                            "index {} at position {} is outside [0, {})", set[i], i, n);
}

// NumPy's pairwise summation (numpy/core/src/umath/loops_utils.h.src), which add.reduce uses along
// a contiguous axis: fewer than 8 terms in a plain loop; up to 128 in eight interleaved
// accumulators joined as a tree; more split in two at a multiple of 8. It accumulates in T, so a
// float32 sum stays float32, and following its order keeps our rounding the reference's.
template <class T>
T pairwise_sum(const T* a, size_t n, size_t stride) {
    if (n < 8) {
        T res = 0;
        for (size_t i = 0; i < n; ++i) res += a[i * stride];
        return res;
    }
    if (n <= 128) {
        T r[8];
        for (size_t j = 0; j < 8; ++j) r[j] = a[j * stride];
        size_t i = 8;
        for (; i < n - n % 8; i += 8)
            for (size_t j = 0; j < 8; ++j) r[j] += a[(i + j) * stride];
        T res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) res += a[i * stride];
        return res;
    }
    size_t n2 = n / 2;
    n2 -= n2 % 8;
    return pairwise_sum(a, n2, stride) + pairwise_sum(a + n2 * stride, n - n2, stride);
}

// ndarray.mean() of a float32 vector: the float32 pairwise sum is a NumPy scalar, and NumPy 1.x
// divides a float32 scalar by a Python int in float64 before casting the quotient back.
float mean_f32(const std::vector<float>& v) {
    return static_cast<float>(static_cast<double>(pairwise_sum(v.data(), v.size(), 1)) /
                              static_cast<double>(v.size()));
}

// BLAS's float32 dot products (sgemm, sdot) sum in an unspecified, kernel-dependent order; a
// double sum rounded once is within a few float32 ulps of any of them. Float products are exact
// in double.
float dot_f32(const float* a, const float* b, size_t n) {
    double s = 0;
    for (size_t i = 0; i < n; ++i) s += static_cast<double>(a[i]) * static_cast<double>(b[i]);
    return static_cast<float>(s);
}

// np.sum(np.square(m), axis=1): squares rounded to float32, then a float32 pairwise sum per row.
std::vector<float> row_square_sums(std::span<const float> m, size_t n_rows, size_t dim) {
    std::vector<float> out(n_rows), squares(dim);
    for (size_t i = 0; i < n_rows; ++i) {
        for (size_t k = 0; k < dim; ++k) squares[k] = m[i * dim + k] * m[i * dim + k];
        out[i] = pairwise_sum(squares.data(), dim, 1);
    }
    return out;
}

// linalg.norm(d, axis=-1) of float32 d = x - y: sqrt of the float32 pairwise sum of float32 squares.
float norm_of_difference(const float* x, const float* y, size_t dim, std::vector<float>& squares) {
    for (size_t k = 0; k < dim; ++k) {
        const float d = x[k] - y[k];
        squares[k]    = d * d;
    }
    return std::sqrt(pairwise_sum(squares.data(), dim, 1));
}

// The full symmetric matrix from the lower triangle of `a`.
std::vector<double> symmetrised(std::span<const double> a, size_t n) {
    std::vector<double> m(n * n);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j <= i; ++j) m[i * n + j] = m[j * n + i] = a[i * n + j];
    return m;
}

// Householder reduction of the full symmetric `a` [n, n] (overwritten) to tridiagonal T = Q^T a Q:
// d [n] the diagonal, e [n] with e[i] = T[i + 1][i] and e[n - 1] = 0. With `q` non-null it
// receives Q^T [n, n], whose row r is column r of Q. Reflection k maps a's column k below the
// diagonal onto its first entry and is applied to the trailing block as a rank-2 update
// (Golub & Van Loan, Algorithm 8.3.1).
void tridiagonalise(std::vector<double>& a, size_t n, std::vector<double>& d, std::vector<double>& e,
                    std::vector<double>* q) {
    d.assign(n, 0);
    e.assign(n, 0);
    std::vector<double> reflectors(q ? n * n : 0), betas(n, 0), v(n), p(n);
    for (size_t k = 0; k + 2 < n; ++k) {
        const size_t m = n - k - 1;          // the trailing block is rows and columns k+1 .. n-1
        double* x      = &a[k * n + k + 1];  // row k right of the diagonal = column k below it
        double scale   = 0;
        for (size_t i = 0; i < m; ++i) scale = std::max(scale, std::abs(x[i]));
        d[k] = a[k * n + k];
        if (scale == 0) continue;  // already reduced: no reflection, e[k] = 0
        double ss = 0;
        for (size_t i = 0; i < m; ++i) ss += (x[i] / scale) * (x[i] / scale);
        const double norm  = scale * std::sqrt(ss);
        const double alpha = -std::copysign(norm, x[0]);  // the sign that avoids cancellation in v[0]
        std::copy(x, x + m, v.begin());
        v[0] -= alpha;
        const double beta = 1.0 / (norm * (norm + std::abs(x[0])));  // 2 / (v . v)
        e[k]              = alpha;
        double pv         = 0;
        for (size_t r = 0; r < m; ++r) {
            const double* row = &a[(k + 1 + r) * n + k + 1];
            double s          = 0;
            for (size_t c = 0; c < m; ++c) s += row[c] * v[c];
            p[r] = beta * s;
            pv += p[r] * v[r];
        }
        const double half = 0.5 * beta * pv;
        for (size_t r = 0; r < m; ++r) p[r] -= half * v[r];  // p is now w = p - (beta/2)(p.v) v
        for (size_t r = 0; r < m; ++r) {
            double* row = &a[(k + 1 + r) * n + k + 1];
            for (size_t c = 0; c < m; ++c) row[c] -= v[r] * p[c] + p[r] * v[c];
        }
        if (q) {
            std::copy(v.begin(), v.begin() + static_cast<long>(m),
                      reflectors.begin() + static_cast<long>(k * n));
            betas[k] = beta;
        }
    }
    if (n >= 2) {
        d[n - 2] = a[(n - 2) * n + n - 2];
        e[n - 2] = a[(n - 1) * n + n - 2];
    }
    d[n - 1] = a[(n - 1) * n + n - 1];
    if (!q) return;
    // Q = H_0 H_1 ... H_{n-3}, built from the right end so that each reflection touches only the
    // trailing block where the partial product differs from the identity.
    std::vector<double>& qt = *q;
    std::vector<double> full(n * n, 0), u(n);
    for (size_t i = 0; i < n; ++i) full[i * n + i] = 1;
    for (size_t k = n >= 3 ? n - 2 : 0; k-- > 0;) {  // k = n-3 .. 0
        const size_t m   = n - k - 1;
        const double* vk = &reflectors[k * n];
        if (betas[k] != 0) {
            std::fill(u.begin(), u.end(), 0.0);
            for (size_t s = 0; s < m; ++s) {
                const double* row = &full[(k + 1 + s) * n + k + 1];
                for (size_t c = 0; c < m; ++c) u[c] += vk[s] * row[c];
            }
            for (size_t r = 0; r < m; ++r) {
                double* row     = &full[(k + 1 + r) * n + k + 1];
                const double br = betas[k] * vk[r];
                for (size_t c = 0; c < m; ++c) row[c] -= br * u[c];
            }
        }
    }
    qt.assign(n * n, 0);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j) qt[j * n + i] = full[i * n + j];
}

// Eigenvalues of the tridiagonal (d, e) by the implicit QL algorithm with Wilkinson shifts
// (Numerical Recipes' tqli, EISPACK's tql2), overwriting d. With `zt` non-null, each plane rotation
// of columns i, i+1 is applied to rows i, i+1 of zt (the transposed eigenvector matrix, so the
// updates run along contiguous rows).
void tridiagonal_ql(std::vector<double>& d, std::vector<double>& e, size_t n, std::vector<double>* zt) {
    double norm = 0;
    for (size_t i = 0; i < n; ++i)
        norm = std::max(norm, std::abs(d[i]) + std::abs(e[i]) + (i > 0 ? std::abs(e[i - 1]) : 0.0));
    // Split where a coupling is below eps |T| (EISPACK tql2's test): that moves no eigenvalue by
    // more than the Householder step's own backward error. A test relative to the neighbouring
    // diagonal alone (Numerical Recipes') never passes on the near-zero block of a rank-deficient
    // covariance, whose couplings cannot drop below the rounding noise, eps |T|, that the
    // rotations through the large eigenvalues leave in them.
    const double negligible = kEps * norm;
    for (size_t l = 0; l < n; ++l) {
        for (int iteration = 0;; ++iteration) {
            size_t m = l;
            while (m + 1 < n && std::abs(e[m]) > negligible) ++m;
            if (m == l) break;
            PF_CHECK(iteration < 60, "the QL iteration for eigenvalue {} of {} did not converge", l, n);
            double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            double r = std::hypot(g, 1.0);
            g        = d[m] - d[l] + e[l] / (g + std::copysign(r, g));
            double s = 1, c = 1, p = 0;
            bool underflow = false;
            for (size_t i = m; i-- > l;) {
                const double f = s * e[i];
                const double b = c * e[i];
                r              = std::hypot(f, g);
                e[i + 1]       = r;
                if (r == 0) {  // the rotation underflowed: the block has split at i + 1
                    d[i + 1] -= p;
                    e[m]      = 0;
                    underflow = true;
                    break;
                }
                s        = f / r;
                c        = g / r;
                g        = d[i + 1] - p;
                r        = (d[i] - g) * s + 2.0 * c * b;
                p        = s * r;
                d[i + 1] = g + p;
                g        = c * r - b;
                if (zt) {
                    double* zi  = &(*zt)[i * n];
                    double* zi1 = &(*zt)[(i + 1) * n];
                    for (size_t k = 0; k < n; ++k) {
                        const double h = zi1[k];
                        zi1[k]         = s * zi[k] + c * h;
                        zi[k]          = c * zi[k] - s * h;
                    }
                }
            }
            if (underflow) continue;
            d[l] -= p;
            e[l] = g;
            e[m] = 0;
        }
    }
}

// c = a b for row-major [n, n] matrices, in i-k-j order so the inner loop runs along rows.
std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b, size_t n) {
    std::vector<double> c(n * n, 0);
    for (size_t i = 0; i < n; ++i) {
        double* ci = &c[i * n];
        for (size_t k = 0; k < n; ++k) {
            const double aik = a[i * n + k];
            if (aik == 0) continue;
            const double* bk = &b[k * n];
            for (size_t j = 0; j < n; ++j) ci[j] += aik * bk[j];
        }
    }
    return c;
}

void check_square(std::span<const double> a, size_t n, const char* name) {
    PF_EXPECT_INPUT(n >= 1, arg(name), "needs n >= 1");
    PF_EXPECT_INPUT(a.size() == n * n, arg(name), "holds {} values, expected [{}, {}]", a.size(), n, n);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j <= i; ++j)
            PF_EXPECT_INPUT(
                std::isfinite(a[i * n + j]), arg(name),
                "entry [{}, {}] is {}: the matrix must be finite (NaN or inf in the activations?)", i, j,
                a[i * n + j]);
}

}  // namespace

std::vector<float> euclidean_distance_matrix(std::span<const float> a, size_t n_a, std::span<const float> b,
                                             size_t n_b, size_t dim) {
    check_matrix(a, n_a, dim, "matrix1");
    check_matrix(b, n_b, dim, "matrix2");
    const std::vector<float> sq_a = row_square_sums(a, n_a, dim);  // d2 [n_a, 1]
    const std::vector<float> sq_b = row_square_sums(b, n_b, dim);  // d3 [n_b]
    std::vector<float> dist(n_a * n_b);                            // [n_a, n_b]
    for (size_t i = 0; i < n_a; ++i)
        for (size_t j = 0; j < n_b; ++j) {
            // (d1 + d2) + d3 as NumPy's broadcasting evaluates it, then sqrt: no clamp (M1).
            const float d1    = -2.0f * dot_f32(&a[i * dim], &b[j * dim], dim);
            dist[i * n_b + j] = std::sqrt((d1 + sq_a[i]) + sq_b[j]);
        }
    return dist;
}

std::vector<int64_t> top_k_counts(std::span<const float> dist, size_t n, size_t top_k) {
    PF_EXPECT_INPUT(n >= 1 && dist.size() == n * n, arg("dist"), "holds {} values, expected [{}, {}]",
                    dist.size(), n, n);
    PF_EXPECT_INPUT(top_k >= 1 && top_k <= n, arg("top_k"), "must lie in [1, {}], got {}", n, top_k);
    std::vector<int64_t> counts(top_k, 0);
    for (size_t i = 0; i < n; ++i) {
        const float* row = &dist[i * n];
        const float gt   = row[i];
        // The match's position in a stable ascending order with NaN last, without sorting the row.
        size_t rank = 0;
        for (size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            const bool before =
                std::isnan(gt) ? (!std::isnan(row[j]) || j < i) : (row[j] < gt || (row[j] == gt && j < i));
            rank += before ? 1 : 0;
        }
        for (size_t k = rank; k < top_k; ++k) ++counts[k];
    }
    return counts;
}

MatchingScore matching_score(std::span<const float> text, std::span<const float> motion, size_t n_rows,
                             size_t dim, size_t batch_size, size_t top_k) {
    check_matrix(text, n_rows, dim, "text");
    check_matrix(motion, n_rows, dim, "motion");
    PF_EXPECT_INPUT(
        batch_size >= 1 && n_rows >= batch_size, arg("batch_size"),
        "needs 1 <= batch_size <= rows ({}), got {}: a partial batch is dropped, so no rows would count",
        n_rows, batch_size);
    PF_EXPECT_INPUT(top_k >= 1 && top_k <= batch_size, arg("top_k"),
                    "must lie in [1, batch_size = {}], got {}", batch_size, top_k);
    MatchingScore out;
    out.top_k_counts.assign(top_k, 0);
    const size_t n_batches = n_rows / batch_size;
    double trace_sum       = 0;  // Python's `matching_score_sum = 0` promotes the float32 traces
    for (size_t batch = 0; batch < n_batches; ++batch) {
        const size_t offset = batch * batch_size * dim;
        const std::vector<float> dist =
            euclidean_distance_matrix(text.subspan(offset, batch_size * dim), batch_size,
                                      motion.subspan(offset, batch_size * dim), batch_size, dim);
        const float trace = pairwise_sum(dist.data(), batch_size, batch_size + 1);
        out.batch_traces.push_back(trace);
        trace_sum += trace;
        const std::vector<int64_t> counts = top_k_counts(dist, batch_size, top_k);
        for (size_t k = 0; k < top_k; ++k) out.top_k_counts[k] += counts[k];
    }
    out.n_rows_used = n_batches * batch_size;
    out.mm_dist     = trace_sum / static_cast<double>(out.n_rows_used);
    for (int64_t c : out.top_k_counts)
        out.r_precision.push_back(static_cast<double>(c) / static_cast<double>(out.n_rows_used));
    return out;
}

ActivationStatistics activation_statistics(std::span<const float> x, size_t n, size_t dim) {
    check_matrix(x, n, dim, "activations");
    PF_EXPECT_INPUT(n >= 2, arg("activations"), "needs at least 2 rows for a covariance (ddof = 1), got {}",
                    n);
    ActivationStatistics s;
    s.dim = dim;
    // np.mean over axis 0 adds row after row into a float32 accumulator (a strided reduction, not
    // pairwise) and divides in float32 (M4).
    s.mean.assign(dim, 0.0f);
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < dim; ++k) s.mean[k] += x[i * dim + k];
    for (float& m : s.mean) m /= static_cast<float>(n);
    // np.cov: the float64 copy is centred on its own float64 mean, c = X X^T, then c *= 1 / (n - 1).
    std::vector<double> centred(n * dim), mean64(dim, 0.0);
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < dim; ++k) mean64[k] += x[i * dim + k];
    for (double& m : mean64) m /= static_cast<double>(n);
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < dim; ++k) centred[i * dim + k] = x[i * dim + k] - mean64[k];
    s.cov.assign(dim * dim, 0.0);  // [dim, dim]
    for (size_t i = 0; i < n; ++i) {
        const double* row = &centred[i * dim];
        for (size_t a = 0; a < dim; ++a) {
            double* cov_a = &s.cov[a * dim];
            for (size_t b = 0; b <= a; ++b) cov_a[b] += row[a] * row[b];
        }
    }
    const double factor = 1.0 / static_cast<double>(n - 1);
    for (size_t a = 0; a < dim; ++a)
        for (size_t b = 0; b <= a; ++b) s.cov[a * dim + b] = s.cov[b * dim + a] = s.cov[a * dim + b] * factor;
    return s;
}

SymmetricEigen symmetric_eigen(std::span<const double> a, size_t n, bool want_vectors) {
    check_square(a, n, "matrix");
    std::vector<double> m = symmetrised(a, n), d, e;
    SymmetricEigen out;
    std::vector<double>* zt = want_vectors ? &out.vectors : nullptr;
    tridiagonalise(m, n, d, e, zt);
    tridiagonal_ql(d, e, n, zt);
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return d[i] < d[j]; });
    out.values.resize(n);
    for (size_t k = 0; k < n; ++k) out.values[k] = d[order[k]];
    if (want_vectors) {
        std::vector<double> sorted(n * n);
        for (size_t k = 0; k < n; ++k) std::copy_n(&out.vectors[order[k] * n], n, &sorted[k * n]);
        out.vectors = std::move(sorted);
    }
    return out;
}

double trace_sqrt_product(std::span<const double> a, std::span<const double> b, size_t n) {
    check_square(a, n, "sigma1");
    check_square(b, n, "sigma2");
    // r = a^(1/2) = V diag(sqrt(lambda)) V^T, summed as sqrt(lambda_k) v_k v_k^T.
    const SymmetricEigen ea = symmetric_eigen(a, n, true);
    std::vector<double> r(n * n, 0.0);
    for (size_t k = 0; k < n; ++k) {
        if (!(ea.values[k] > 0)) continue;  // rank deficiency or rounding below zero: clip to 0
        const double root = std::sqrt(ea.values[k]);
        const double* v   = &ea.vectors[k * n];
        for (size_t i = 0; i < n; ++i) {
            const double wi = root * v[i];
            double* ri      = &r[i * n];
            for (size_t j = 0; j < n; ++j) ri[j] += wi * v[j];
        }
    }
    const std::vector<double> rbr = multiply(r, multiply(symmetrised(b, n), r, n), n);  // [n, n]
    const SymmetricEigen e        = symmetric_eigen(rbr, n, false);
    double trace                  = 0;
    for (double lambda : e.values) trace += lambda > 0 ? std::sqrt(lambda) : 0.0;
    return trace;
}

FrechetDistance frechet_distance(const ActivationStatistics& real, const ActivationStatistics& generated) {
    const size_t n = real.dim;
    PF_EXPECT_INPUT(n >= 1 && real.mean.size() == n && real.cov.size() == n * n, arg("real"),
                    "statistics are inconsistent: dim {}, {} means, {} covariance entries", n,
                    real.mean.size(), real.cov.size());
    PF_EXPECT_INPUT(generated.dim == n && generated.mean.size() == n && generated.cov.size() == n * n,
                    arg("generated"), "statistics have dim {} (means {}), expected {} as the real ones",
                    generated.dim, generated.mean.size(), n);
    FrechetDistance f;
    std::vector<float> diff(n);
    for (size_t k = 0; k < n; ++k) diff[k] = real.mean[k] - generated.mean[k];
    f.diff_dot_diff      = dot_f32(diff.data(), diff.data(), n);
    f.trace_cov1         = pairwise_sum(real.cov.data(), n, n + 1);
    f.trace_cov2         = pairwise_sum(generated.cov.data(), n, n + 1);
    f.trace_sqrt_product = trace_sqrt_product(real.cov, generated.cov, n);
    // float32 diff.dot(diff) + float64 traces: float64 from the first addition on, left to right.
    f.fid = static_cast<double>(f.diff_dot_diff) + f.trace_cov1 + f.trace_cov2 - 2.0 * f.trace_sqrt_product;
    return f;
}

float diversity(std::span<const float> x, size_t n, size_t dim, std::span<const int64_t> first,
                std::span<const int64_t> second) {
    check_matrix(x, n, dim, "activation");
    check_indices(first, second, n);
    std::vector<float> dist(first.size()), squares(dim);  // [k]
    for (size_t i = 0; i < first.size(); ++i)
        dist[i] = norm_of_difference(&x[static_cast<size_t>(first[i]) * dim],
                                     &x[static_cast<size_t>(second[i]) * dim], dim, squares);
    return mean_f32(dist);
}

float multimodality(std::span<const float> x, size_t n_texts, size_t n_repeats, size_t dim,
                    std::span<const int64_t> first, std::span<const int64_t> second) {
    PF_EXPECT_INPUT(n_texts >= 1 && n_repeats >= 1 && dim >= 1 && x.size() == n_texts * n_repeats * dim,
                    arg("activation"), "holds {} values, expected [{}, {}, {}]", x.size(), n_texts, n_repeats,
                    dim);
    check_indices(first, second, n_repeats);
    const size_t k = first.size();
    // dist [n_texts, k] is C-contiguous, so its mean is one pairwise sum over all n_texts * k.
    std::vector<float> dist(n_texts * k), squares(dim);
    for (size_t t = 0; t < n_texts; ++t) {
        const float* text = &x[t * n_repeats * dim];
        for (size_t i = 0; i < k; ++i)
            dist[t * k + i] = norm_of_difference(&text[static_cast<size_t>(first[i]) * dim],
                                                 &text[static_cast<size_t>(second[i]) * dim], dim, squares);
    }
    return mean_f32(dist);
}

}  // namespace phasefusion::eval
