#pragma once

// The few CBLAS declarations the runtime uses (infer/blas_library.h), for the browser build, which
// has no system BLAS; infer/blas_builtin.cpp implements cblas_sgemm's row-major A B^T case.

#ifdef __cplusplus
extern "C" {
#endif

typedef enum CBLAS_ORDER { CblasRowMajor = 101, CblasColMajor = 102 } CBLAS_ORDER;
typedef enum CBLAS_TRANSPOSE { CblasNoTrans = 111, CblasTrans = 112, CblasConjTrans = 113 } CBLAS_TRANSPOSE;

void cblas_sgemm(CBLAS_ORDER order, CBLAS_TRANSPOSE trans_a, CBLAS_TRANSPOSE trans_b, int M, int N, int K,
                 float alpha, const float* A, int lda, const float* B, int ldb, float beta, float* C,
                 int ldc);

#ifdef __cplusplus
}
#endif
