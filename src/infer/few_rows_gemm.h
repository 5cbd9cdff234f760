#pragma once

namespace phasefusion::infer {

// C [M, N] += A [M, K] B^T (B [N, K]) for the few rows of the denoiser and the text encoder (M <=
// kFewRows: a dozen tokens times the guidance passes). Each row of B, a weight matrix's output, is
// read from memory once and used for every row of A while it sits in L1; OpenBLAS packs B first,
// which for M this small is most of the work (the paper model's 67 MB of weights a step). AVX2 +
// FMA where the CPU has them, else OpenBLAS. The sums run in another order than OpenBLAS's, so
// results differ in the last bits; the same input gives the same bits on one machine.
constexpr int kFewRows = 32;
void gemm_abt_few_rows(const float* A, const float* B, float* C, int M, int N, int K);

}  // namespace phasefusion::infer
