#include "infer/dense_ops.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "infer/blas_library.h"
#include "infer/few_rows_gemm.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {

void gemm_abt(const float* A, const float* B, float* C, int M, int N, int K, float beta) {
    BlasLibrary::get().sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, M, N, K, 1.0f, A, K, B, K, beta, C, N);
}

void Linear::forward(const float* x, int rows, float* y) const {
    for (int r = 0; r < rows; ++r) std::copy(bias.begin(), bias.end(), y + static_cast<size_t>(r) * out);
    // The few-rows kernel wins while the matrix stays in L2 (the bundled model's 256-wide layers:
    // a denoiser step 1.87 -> 1.01 ms); streaming a larger one from memory, OpenBLAS's prefetching
    // wins (the paper model's 512 x 1536: 50 steps 0.50 s, 0.55 s with the kernel; bench_runtime).
    constexpr size_t kFewRowsMaxBytes = size_t{1} << 20;
    if (rows <= kFewRows && static_cast<size_t>(in) * out * sizeof(float) <= kFewRowsMaxBytes)
        gemm_abt_few_rows(x, weight.data(), y, rows, out, in);
    else
        gemm_abt(x, weight.data(), y, rows, out, in, 1.0f);
}

Linear Linear::read(const io::BundleReader& r, const std::string& name, int in, int out) {
    Linear l;
    auto t = r.tensor(name + ".weight");
    PF_EXPECT_INPUT(t.shape.size() == 2, (Where{r.source(), 0, "entry " + name + ".weight"}),
                    "expected a matrix [out, in]");
    l.out    = static_cast<int>(t.shape[0]);
    l.in     = static_cast<int>(t.shape[1]);
    l.weight = read_weights(r, name + ".weight", {out, in});
    l.bias   = read_weights(r, name + ".bias", {l.out});
    return l;
}

void LayerNorm::forward(float* x, int rows) const {
    const size_t d = weight.size();
    for (int r = 0; r < rows; ++r) {
        float* v    = x + static_cast<size_t>(r) * d;
        double mean = 0, var = 0;
        for (size_t i = 0; i < d; ++i) mean += v[i];
        mean /= static_cast<double>(d);
        for (size_t i = 0; i < d; ++i) var += (v[i] - mean) * (v[i] - mean);
        var /= static_cast<double>(d);
        const float rstd = static_cast<float>(1.0 / std::sqrt(var + 1e-5));
        const float m    = static_cast<float>(mean);
        for (size_t i = 0; i < d; ++i) v[i] = (v[i] - m) * rstd * weight[i] + bias[i];
    }
}

LayerNorm LayerNorm::read(const io::BundleReader& r, const std::string& name, int dim) {
    return {read_weights(r, name + ".weight", {dim}), read_weights(r, name + ".bias", {dim})};
}

void gelu_inplace(float* x, size_t n) {
    for (size_t i = 0; i < n; ++i)
        x[i] = 0.5f * x[i] * (1.0f + std::erf(x[i] * static_cast<float>(M_SQRT1_2)));
}

void elu_inplace(float* x, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (x[i] <= 0) x[i] = std::expm1(x[i]);
}

void silu_inplace(float* x, size_t n) {
    for (size_t i = 0; i < n; ++i) x[i] = x[i] / (1.0f + std::exp(-x[i]));
}

int set_blas_threads(int n) {
    const BlasLibrary& blas = BlasLibrary::get();
    const int had           = blas.get_num_threads();
    if (n > 0 && n != had) blas.set_num_threads(n);
    return had;
}

SingleThreadedBlas::SingleThreadedBlas() : had_(set_blas_threads(1)) {}
SingleThreadedBlas::~SingleThreadedBlas() {
    set_blas_threads(had_);
}

}  // namespace phasefusion::infer
