#include "infer/few_rows_gemm.h"

#include <algorithm>
#include <cstddef>

#include "core/error.h"
#include "infer/dense_ops.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace phasefusion::infer {

namespace {

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) float horizontal_sum(__m256 v) {
    const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    const __m128 t = _mm_add_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 1)));
}

// Four rows of A against two rows of B: each vector load feeds two (A) or four (B) of the eight
// running sums, which keeps the loads from L1 below the FMA rate.
__attribute__((target("avx2,fma"))) void four_by_two(const float* const a[4], const float* b0,
                                                     const float* b1, int K, float out0[4], float out1[4]) {
    __m256 s[4][2];
    for (auto& row : s) row[0] = row[1] = _mm256_setzero_ps();
    int k = 0;
    for (; k + 8 <= K; k += 8) {
        const __m256 w0 = _mm256_loadu_ps(b0 + k), w1 = _mm256_loadu_ps(b1 + k);
        for (int i = 0; i < 4; ++i) {
            const __m256 x = _mm256_loadu_ps(a[i] + k);
            s[i][0]        = _mm256_fmadd_ps(x, w0, s[i][0]);
            s[i][1]        = _mm256_fmadd_ps(x, w1, s[i][1]);
        }
    }
    for (int i = 0; i < 4; ++i) {
        out0[i] = horizontal_sum(s[i][0]);
        out1[i] = horizontal_sum(s[i][1]);
        for (int j = k; j < K; ++j) {
            out0[i] += a[i][j] * b0[j];
            out1[i] += a[i][j] * b1[j];
        }
    }
}

__attribute__((target("avx2,fma"))) void gemm_avx2(const float* A, const float* B, float* C, int M, int N,
                                                   int K) {
    for (int n = 0; n < N; n += 2) {
        // An odd last column pairs with itself; only the real columns are written.
        const int n1    = std::min(n + 1, N - 1);
        const float* b0 = B + static_cast<size_t>(n) * K;
        const float* b1 = B + static_cast<size_t>(n1) * K;
        for (int m0 = 0; m0 < M; m0 += 4) {
            // A short last group repeats its last row; only the real rows are written.
            const float* a[4];
            for (int i = 0; i < 4; ++i) a[i] = A + static_cast<size_t>(std::min(m0 + i, M - 1)) * K;
            float s0[4], s1[4];
            four_by_two(a, b0, b1, K, s0, s1);
            for (int i = 0; i < 4 && m0 + i < M; ++i) {
                C[static_cast<size_t>(m0 + i) * N + n] += s0[i];
                if (n1 != n) C[static_cast<size_t>(m0 + i) * N + n1] += s1[i];
            }
        }
    }
}

bool has_avx2_fma() {
    static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    return yes;
}
#endif

}  // namespace

void gemm_abt_few_rows(const float* A, const float* B, float* C, int M, int N, int K) {
    PF_CHECK(M >= 1 && M <= kFewRows, "gemm_abt_few_rows takes 1..{} rows, got {}", kFewRows, M);
#if defined(__x86_64__)
    if (has_avx2_fma()) return gemm_avx2(A, B, C, M, N, K);
#endif
    gemm_abt(A, B, C, M, N, K, 1.0f);
}

}  // namespace phasefusion::infer
