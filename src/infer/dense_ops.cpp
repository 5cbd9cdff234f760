#include "infer/dense_ops.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "infer/blas_library.h"
#include "infer/compute_threads.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {

void gemm_abt(const float* A, const float* B, float* C, int M, int N, int K, float beta) {
    BlasLibrary::get().sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, M, N, K, 1.0f, A, K, B, K, beta, C, N);
}

void Linear::forward(const float* x, int rows, float* y) const {
    for (int r = 0; r < rows; ++r) std::copy(bias.begin(), bias.end(), y + static_cast<size_t>(r) * out);
    // Below this a product takes ~0.1 ms or less and the handover eats what a second thread saves
    // (the bundled model's 256-wide layers); the paper model's 512 x 1536 and 1024 x 512 split.
    constexpr size_t kSplitBytes = size_t{1} << 20;
    const int panels             = weight.n_panels();
    if (weight.bytes() < kSplitBytes || ComputeThreads::count() == 1 || panels < 2) {
        weight.multiply_add(x, rows, y, 0, panels);
        return;
    }
    ComputeThreads::run(
        [&](int i, int n) { weight.multiply_add(x, rows, y, panels * i / n, panels * (i + 1) / n); });
}

namespace {
// The file's [out, in] floats, read once into a buffer that every matrix of a load reuses (a fresh
// one each would fault its pages in each time), then packed into weight memory.
PackedMatrix read_packed(const io::BundleReader& r, const std::string& name,
                         const std::vector<int64_t>& shape) {
    thread_local std::vector<float> buffer;
    const size_t n = r.f32_size(name, shape);
    if (buffer.size() < n) buffer.resize(n);
    r.f32_into(name, shape, std::span(buffer.data(), n));
    return PackedMatrix::pack(buffer.data(), static_cast<int>(shape[0]), static_cast<int>(shape[1]));
}
}  // namespace

Linear Linear::read(const io::BundleReader& r, const std::string& name, int in, int out) {
    auto t = r.tensor(name + ".weight");
    PF_EXPECT_INPUT(t.shape.size() == 2, (Where{r.source(), 0, "entry " + name + ".weight"}),
                    "expected a matrix [out, in]");
    r.f32_size(name + ".weight", {out, in});  // the dtype and the sizes asked for, with f32()'s errors
    return read(r, name + ".weight", name + ".bias", static_cast<int>(t.shape[1]),
                static_cast<int>(t.shape[0]));
}

Linear Linear::read(const io::BundleReader& r, const std::string& weight, const std::string& bias, int in,
                    int out) {
    Linear l;
    l.in     = in;
    l.out    = out;
    l.weight = read_packed(r, weight, {out, in});
    l.bias   = read_weights(r, bias, {out});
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
    // Asked of this thread's count, not the process-wide one: a thread that skipped the call because
    // the process-wide count already said n (a server worker, a library caller's thread) ran every
    // product on its own default team whatever it asked for, with other rounding.
    const int here = blas.threads_on_this_thread ? blas.threads_on_this_thread() : had;
    if (n > 0 && n != here) blas.set_num_threads(n);
    return had;
}

}  // namespace phasefusion::infer
