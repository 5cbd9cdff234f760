// BlasLibrary (infer/blas_library.h) for the browser build, in place of blas_library.cpp: there is
// no OpenBLAS to open in WebAssembly, and the runtime needs one product from it, the PAE decoder's
// convolutions as C [M, N] = A [M, K] B^T + beta C with B the layer's weights [N, K]. B is packed
// per call into panels of kCols outputs stored input-major, as PackedMatrix does for the Linears
// (with M in the hundreds, packing costs well under 1 % of the product), so each A value, broadcast
// once, meets a row of the panel; with SIMD128 that is kRows x kCols = 8 sums and 4 panel vectors
// live, which fit the 16 vector registers the engine maps them onto (3 rows spill: 20 % slower).
#include <algorithm>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "infer/blas_library.h"

#ifdef __wasm_simd128__
#include <wasm_simd128.h>
#endif

namespace phasefusion::infer {
namespace {

constexpr int kCols = 16;
constexpr int kRows = 2;

// C[r, 0..n) += acc: only the panel's real columns.
inline void add_row(float* c, const float* acc, int n) {
    for (int j = 0; j < n; ++j) c[j] += acc[j];
}

template <int R>
void rows_panel(const float* A, int lda, const float* panel, int K, float* C, int ldc, int n) {
#ifdef __wasm_simd128__
    v128_t acc[R][4];
    for (auto& a : acc) a[0] = a[1] = a[2] = a[3] = wasm_f32x4_splat(0.f);
    for (int k = 0; k < K; ++k) {
        const float* w  = panel + static_cast<size_t>(k) * kCols;
        const v128_t w0 = wasm_v128_load(w), w1 = wasm_v128_load(w + 4), w2 = wasm_v128_load(w + 8),
                     w3 = wasm_v128_load(w + 12);
        for (int r = 0; r < R; ++r) {
            const v128_t x = wasm_f32x4_splat(A[static_cast<size_t>(r) * lda + k]);
            acc[r][0]      = wasm_f32x4_add(acc[r][0], wasm_f32x4_mul(x, w0));
            acc[r][1]      = wasm_f32x4_add(acc[r][1], wasm_f32x4_mul(x, w1));
            acc[r][2]      = wasm_f32x4_add(acc[r][2], wasm_f32x4_mul(x, w2));
            acc[r][3]      = wasm_f32x4_add(acc[r][3], wasm_f32x4_mul(x, w3));
        }
    }
    for (int r = 0; r < R; ++r) {
        alignas(16) float t[kCols];
        for (int v = 0; v < 4; ++v) wasm_v128_store(t + 4 * v, acc[r][v]);
        add_row(C + static_cast<size_t>(r) * ldc, t, n);
    }
#else
    float acc[R][kCols] = {};
    for (int k = 0; k < K; ++k) {
        const float* w = panel + static_cast<size_t>(k) * kCols;
        for (int r = 0; r < R; ++r) {
            const float x = A[static_cast<size_t>(r) * lda + k];
            for (int j = 0; j < kCols; ++j) acc[r][j] += x * w[j];
        }
    }
    for (int r = 0; r < R; ++r) add_row(C + static_cast<size_t>(r) * ldc, acc[r], n);
#endif
}

void sgemm_abt(int M, int N, int K, const float* A, int lda, const float* B, int ldb, float beta, float* C,
               int ldc) {
    if (beta != 1.f)
        for (int m = 0; m < M; ++m) {
            float* c = C + static_cast<size_t>(m) * ldc;
            if (beta == 0.f)
                std::fill(c, c + N, 0.f);
            else
                for (int j = 0; j < N; ++j) c[j] *= beta;
        }
    thread_local std::vector<float> panel;
    panel.resize(static_cast<size_t>(K) * kCols);
    for (int p = 0; p < N; p += kCols) {
        const int n = std::min(kCols, N - p);
        for (int k = 0; k < K; ++k) {
            float* row = panel.data() + static_cast<size_t>(k) * kCols;
            for (int j = 0; j < n; ++j) row[j] = B[static_cast<size_t>(p + j) * ldb + k];
            std::fill(row + n, row + kCols, 0.f);
        }
        int m = 0;
        for (; m + kRows <= M; m += kRows)
            rows_panel<kRows>(A + static_cast<size_t>(m) * lda, lda, panel.data(), K,
                              C + static_cast<size_t>(m) * ldc + p, ldc, n);
        for (; m < M; ++m)
            rows_panel<1>(A + static_cast<size_t>(m) * lda, lda, panel.data(), K,
                          C + static_cast<size_t>(m) * ldc + p, ldc, n);
    }
}

}  // namespace

std::string preferred_openblas_coretype() {
    return "";
}

const BlasLibrary& BlasLibrary::get() {
    static const BlasLibrary lib = [] {
        BlasLibrary b;
        b.sgemm           = &cblas_sgemm;
        b.set_num_threads = [](int) {};
        b.get_num_threads = [] { return 1; };
        return b;
    }();
    return lib;
}

}  // namespace phasefusion::infer

extern "C" void cblas_sgemm(CBLAS_ORDER order, CBLAS_TRANSPOSE trans_a, CBLAS_TRANSPOSE trans_b, int M, int N,
                            int K, float alpha, const float* A, int lda, const float* B, int ldb, float beta,
                            float* C, int ldc) {
    PF_CHECK(order == CblasRowMajor && trans_a == CblasNoTrans && trans_b == CblasTrans && alpha == 1.f,
             "the built-in sgemm does row-major C = A B^T + beta C only");
    phasefusion::infer::sgemm_abt(M, N, K, A, lda, B, ldb, beta, C, ldc);
}
