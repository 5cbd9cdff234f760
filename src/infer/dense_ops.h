#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "infer/packed_matrix.h"
#include "infer/weights.h"

namespace phasefusion::infer {

// The dense building blocks of the torch-free runtime, float32, row-major, over plain buffers.
// They compute what the torch modules of the same name compute (torch.nn.Linear, LayerNorm with
// eps 1e-5, exact-erf GELU, ELU with alpha 1, SiLU), so a weight file reads the same either way.

// torch.nn.Linear: y [rows, out] = x [rows, in] W^T + b, W [out, in] as the module stores it.
struct Linear {
    int in = 0, out = 0;
    PackedMatrix weight;  // [out, in], in panels
    Weights bias;         // [out]

    // On the packed kernel, split by panels over ComputeThreads where the matrix is large enough
    // to repay the handover (kSplitBytes).
    void forward(const float* x, int rows, float* y) const;
    // NAME.weight and NAME.bias of `r`; in/out < 0 take the file's sizes, else must match them.
    static Linear read(const io::BundleReader& r, const std::string& name, int in = -1, int out = -1);
    // WEIGHT [out, in] and BIAS [out] by their own entry names (nn.MultiheadAttention's in_proj).
    static Linear read(const io::BundleReader& r, const std::string& weight, const std::string& bias, int in,
                       int out);
};

struct LayerNorm {
    Weights weight, bias;                    // [dim]
    void forward(float* x, int rows) const;  // in place
    static LayerNorm read(const io::BundleReader& r, const std::string& name, int dim);
};

void gelu_inplace(float* x, size_t n);  // 0.5 x (1 + erf(x / sqrt 2)), torch's default
void elu_inplace(float* x, size_t n);   // alpha 1
void silu_inplace(float* x, size_t n);

// C [M, N] = A [M, K] B^T (B [N, K]) + beta C, row-major (cblas_sgemm).
void gemm_abt(const float* A, const float* B, float* C, int M, int N, int K, float beta);

// The threads BLAS may use on the calling thread (0: leave as is). Returns the number it had.
int set_blas_threads(int n);

}  // namespace phasefusion::infer
