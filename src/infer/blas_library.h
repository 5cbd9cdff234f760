#pragma once

// OpenBLAS, opened on first use instead of linked. Two reasons, both measured on this project's
// 2-core machine: its load-time initialisation costs every process 7 ms (half of `phasefusion
// --version`), which only generation needs to pay; and the library picks its kernels once, as it
// loads, from its CPU table, which in Debian's 0.3.21 gives AVX-512 CPUs it does not know (AMD Zen 4)
// its AVX2 kernels. Where the CPU has AVX-512 F/DQ/BW/VL and the user set no OPENBLAS_CORETYPE, it
// is opened with the SkylakeX kernels (decode 26 %, a whole request 25 % faster here; the numbers
// differ from the AVX2 kernels' in the last bits only, and the same seed still gives the same
// bytes on one machine).

#include <cblas.h>

#include <string>

namespace phasefusion::infer {

struct BlasLibrary {
    decltype(&cblas_sgemm) sgemm = nullptr;
    void (*set_num_threads)(int) = nullptr;
    int (*get_num_threads)()     = nullptr;
    // The OpenMP build runs a call on as many threads as the calling thread's own OpenMP setting
    // (omp_get_max_threads), which set_num_threads changes for the calling thread only; null for a
    // build without OpenMP, whose count is the process-wide get_num_threads.
    int (*threads_on_this_thread)() = nullptr;
    std::string kernels;  // "SKYLAKEX" when chosen here, else "" (the library's own choice)

    // Opened once, thread-safe; Io naming the package when libopenblas.so.0 cannot be opened.
    static const BlasLibrary& get();
};

// The OPENBLAS_CORETYPE that get() sets while it opens the library ("SKYLAKEX" or "": the
// library's own choice). A program that links libtorch loads OpenBLAS before main and shares that
// copy; bench_runtime sets this before it starts, so both paths run the kernels generate runs.
std::string preferred_openblas_coretype();

}  // namespace phasefusion::infer
