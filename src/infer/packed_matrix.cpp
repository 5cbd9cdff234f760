#include "infer/packed_matrix.h"

#include <algorithm>
#include <cstring>
#include <string_view>

#include "core/error.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif
#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace phasefusion::infer {

namespace {

constexpr int P = PackedMatrix::kPanel;

// C[r, 0..n) += acc[r][0..n): a whole panel straight from registers, a short last one through a
// buffer (only the real columns are written).
inline void add_row(float* c, const float* acc, int n) {
    for (int j = 0; j < n; ++j) c[j] += acc[j];
}

void panel_portable(const float* A, int lda, int rows, const float* panel, int K, float* C, int ldc, int n) {
    for (int r = 0; r < rows; ++r) {
        float acc[P]   = {};
        const float* a = A + static_cast<size_t>(r) * lda;
        for (int k = 0; k < K; ++k) {
            const float x  = a[k];
            const float* w = panel + static_cast<size_t>(k) * P;
            for (int j = 0; j < P; ++j) acc[j] += x * w[j];
        }
        add_row(C + static_cast<size_t>(r) * ldc, acc, n);
    }
}

// Rows in groups of G by Rows<G>, the rest (fewer than G) by the kernel of their own count.
template <template <int> class Rows, int G, int... Tails>
void panel_in_groups(const float* A, int lda, int rows, const float* panel, int K, float* C, int ldc, int n) {
    int r = 0;
    for (; r + G <= rows; r += G)
        Rows<G>::run(A + static_cast<size_t>(r) * lda, lda, panel, K, C + static_cast<size_t>(r) * ldc, ldc,
                     n);
    const int left = rows - r;
    const float* a = A + static_cast<size_t>(r) * lda;
    float* c       = C + static_cast<size_t>(r) * ldc;
    (void)((left == Tails ? (Rows<Tails>::run(a, lda, panel, K, c, ldc, n), true) : false) || ...);
}

#if defined(__x86_64__)
// R rows x 32 columns in 2R zmm accumulators; each k: two panel loads, R broadcasts, 2R FMAs.
// Six rows keep 12 sums in flight, enough to cover the FMA latency on two units.
template <int R>
__attribute__((target("avx512f"))) void rows_avx512(const float* A, int lda, const float* panel, int K,
                                                    float* C, int ldc, int n) {
    __m512 acc[R][2];
    for (auto& a : acc) a[0] = a[1] = _mm512_setzero_ps();
    for (int k = 0; k < K; ++k) {
        const __m512 w0 = _mm512_loadu_ps(panel + static_cast<size_t>(k) * P);
        const __m512 w1 = _mm512_loadu_ps(panel + static_cast<size_t>(k) * P + 16);
        for (int r = 0; r < R; ++r) {
            const __m512 x = _mm512_set1_ps(A[static_cast<size_t>(r) * lda + k]);
            acc[r][0]      = _mm512_fmadd_ps(x, w0, acc[r][0]);
            acc[r][1]      = _mm512_fmadd_ps(x, w1, acc[r][1]);
        }
    }
    for (int r = 0; r < R; ++r) {
        float* c = C + static_cast<size_t>(r) * ldc;
        if (n == P) {
            _mm512_storeu_ps(c, _mm512_add_ps(_mm512_loadu_ps(c), acc[r][0]));
            _mm512_storeu_ps(c + 16, _mm512_add_ps(_mm512_loadu_ps(c + 16), acc[r][1]));
        } else {
            alignas(64) float t[P];
            _mm512_store_ps(t, acc[r][0]);
            _mm512_store_ps(t + 16, acc[r][1]);
            add_row(c, t, n);
        }
    }
}

// R rows x 32 columns in 4R ymm accumulators (R = 3: 12 sums, 4 loads, 3 broadcasts).
template <int R>
__attribute__((target("avx2,fma"))) void rows_avx2(const float* A, int lda, const float* panel, int K,
                                                   float* C, int ldc, int n) {
    __m256 acc[R][4];
    for (auto& a : acc) a[0] = a[1] = a[2] = a[3] = _mm256_setzero_ps();
    for (int k = 0; k < K; ++k) {
        const float* w  = panel + static_cast<size_t>(k) * P;
        const __m256 w0 = _mm256_loadu_ps(w), w1 = _mm256_loadu_ps(w + 8), w2 = _mm256_loadu_ps(w + 16),
                     w3 = _mm256_loadu_ps(w + 24);
        for (int r = 0; r < R; ++r) {
            const __m256 x = _mm256_broadcast_ss(A + static_cast<size_t>(r) * lda + k);
            acc[r][0]      = _mm256_fmadd_ps(x, w0, acc[r][0]);
            acc[r][1]      = _mm256_fmadd_ps(x, w1, acc[r][1]);
            acc[r][2]      = _mm256_fmadd_ps(x, w2, acc[r][2]);
            acc[r][3]      = _mm256_fmadd_ps(x, w3, acc[r][3]);
        }
    }
    for (int r = 0; r < R; ++r) {
        alignas(32) float t[P];
        for (int v = 0; v < 4; ++v) _mm256_store_ps(t + 8 * v, acc[r][v]);
        add_row(C + static_cast<size_t>(r) * ldc, t, n);
    }
}

// The rows left after the whole groups, by a kernel of their own size (templates, so that the
// accumulators stay in registers).
template <int R>
struct Avx512Rows {
    static void run(const float* A, int lda, const float* p, int K, float* C, int ldc, int n) {
        rows_avx512<R>(A, lda, p, K, C, ldc, n);
    }
};
template <int R>
struct Avx2Rows {
    static void run(const float* A, int lda, const float* p, int K, float* C, int ldc, int n) {
        rows_avx2<R>(A, lda, p, K, C, ldc, n);
    }
};

constexpr auto panel_avx512 = panel_in_groups<Avx512Rows, 6, 1, 2, 3, 4, 5>;
constexpr auto panel_avx2   = panel_in_groups<Avx2Rows, 3, 1, 2>;
#endif

#if defined(__wasm_simd128__)
// The browser build with SIMD128: R rows x V vectors of 4 columns, each k one load per vector and
// one broadcast per row. The engine maps v128 values onto the CPU's 16 vector registers (x86-64),
// so the R x V sums plus the V panel values must fit in them.
template <int R, int V>
void rows_simd128(const float* A, int lda, const float* panel, int K, float* C, int ldc, int col, int n) {
    v128_t acc[R][V];
    for (auto& a : acc)
        for (auto& v : a) v = wasm_f32x4_splat(0.f);
    for (int k = 0; k < K; ++k) {
        const float* w = panel + static_cast<size_t>(k) * P + col;
        v128_t wv[V];
        for (int v = 0; v < V; ++v) wv[v] = wasm_v128_load(w + 4 * v);
        for (int r = 0; r < R; ++r) {
            const v128_t x = wasm_v128_load32_splat(A + static_cast<size_t>(r) * lda + k);
            for (int v = 0; v < V; ++v) acc[r][v] = wasm_f32x4_add(acc[r][v], wasm_f32x4_mul(x, wv[v]));
        }
    }
    for (int r = 0; r < R; ++r) {
        alignas(16) float t[4 * V];
        for (int v = 0; v < V; ++v) wasm_v128_store(t + 4 * v, acc[r][v]);
        add_row(C + static_cast<size_t>(r) * ldc + col, t, std::clamp(n - col, 0, 4 * V));
    }
}

template <int R>
struct Simd128Rows {
    static constexpr int kV = 4;  // 16 columns a pass: R = 2 keeps 8 sums and 4 panel values live
    static void run(const float* A, int lda, const float* p, int K, float* C, int ldc, int n) {
        for (int col = 0; col < n; col += 4 * kV) rows_simd128<R, kV>(A, lda, p, K, C, ldc, col, n);
    }
};

constexpr auto panel_simd128 = panel_in_groups<Simd128Rows, 2, 1>;
#endif

using PanelKernel = void (*)(const float*, int, int, const float*, int, float*, int, int);

struct Kernel {
    const char* name;
    PanelKernel fn;
};

Kernel best_kernel() {
#if defined(__x86_64__)
    if (__builtin_cpu_supports("avx512f")) return {"avx512", panel_avx512};
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return {"avx2", panel_avx2};
#endif
#if defined(__wasm_simd128__)
    return {"simd128", panel_simd128};
#endif
    return {"portable", panel_portable};
}

Kernel& current_kernel() {
    static Kernel k = best_kernel();
    return k;
}

}  // namespace

const char* packed_kernel_name() {
    return current_kernel().name;
}

void override_packed_kernel(const char* name) {
    const std::string_view n = name ? name : "";
    Kernel& k                = current_kernel();
    if (n.empty()) {
        k = best_kernel();
        return;
    }
#if defined(__x86_64__)
    if (n == "avx512") {
        PF_CHECK(__builtin_cpu_supports("avx512f"), "this CPU has no AVX-512");
        k = {"avx512", panel_avx512};
        return;
    }
    if (n == "avx2") {
        PF_CHECK(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"),
                 "this CPU has no AVX2 and FMA");
        k = {"avx2", panel_avx2};
        return;
    }
#endif
#if defined(__wasm_simd128__)
    if (n == "simd128") {
        k = {"simd128", panel_simd128};
        return;
    }
#endif
    PF_CHECK(n == "portable", "unknown packed kernel '{}'", n);
    k = {"portable", panel_portable};
}

PackedMatrix PackedMatrix::pack(const float* w, int out, int in) {
    PF_CHECK(out >= 1 && in >= 1, "a packed matrix needs a positive size, got [{}, {}]", out, in);
    PackedMatrix m;
    m.out_           = out;
    m.in_            = in;
    const int panels = m.n_panels();
    m.data_          = Weights::make(static_cast<size_t>(panels) * in * P, [&](float* d) {
        for (int p = 0; p < panels; ++p) {
            float* panel = d + static_cast<size_t>(p) * in * P;
            const int n  = std::min(P, out - p * P);
            for (int k = 0; k < in; ++k) {
                float* row = panel + static_cast<size_t>(k) * P;
                for (int j = 0; j < n; ++j) row[j] = w[static_cast<size_t>(p * P + j) * in + k];
                std::fill(row + n, row + P, 0.f);
            }
        }
    });
    return m;
}

float PackedMatrix::at(int o, int i) const {
    return data_[(static_cast<size_t>(o / P) * in_ + i) * P + o % P];
}

void PackedMatrix::multiply_add(const float* A, int rows, float* C, int panel_begin, int panel_end) const {
    const PanelKernel fn = current_kernel().fn;
    for (int p = panel_begin; p < panel_end; ++p)
        fn(A, in_, rows, data_.data() + static_cast<size_t>(p) * in_ * P, in_, C + p * P, out_,
           std::min(P, out_ - p * P));
}

}  // namespace phasefusion::infer
