#include "infer/blas_library.h"

#include <dlfcn.h>

#include <cstdlib>

#include "core/error.h"

namespace phasefusion::infer {

namespace {

constexpr const char* kLibrary = "libopenblas.so.0";

bool has_avx512_skylake_set() {
#if defined(__x86_64__) || defined(__i386__)
    // libgcc checks the OS's XSAVE state for the AVX-512 registers too.
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
#else
    return false;
#endif
}

template <class Fn>
Fn symbol(void* handle, const char* name) {
    void* p = ::dlsym(handle, name);
    if (!p)
        throw Error(ErrorKind::Internal, Where{kLibrary, 0, name},
                    "OpenBLAS lacks this function; is libopenblas.so.0 OpenBLAS?");
    return reinterpret_cast<Fn>(p);
}

BlasLibrary open_library() {
    BlasLibrary lib;
    // Already loaded (a process that links libtorch, whose BLAS is OpenBLAS too): its kernels stay.
    void* handle = ::dlopen(kLibrary, RTLD_NOW | RTLD_NOLOAD);
    if (!handle) {
        const std::string coretype = preferred_openblas_coretype();
        const bool choose          = !coretype.empty();
        if (choose) ::setenv("OPENBLAS_CORETYPE", coretype.c_str(), 1);
        handle = ::dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
        // Read once by the library's constructor; not passed on to programs this one starts.
        if (choose) ::unsetenv("OPENBLAS_CORETYPE");
        if (handle && choose) lib.kernels = coretype;
    }
    if (!handle) {
        const char* why = ::dlerror();
        throw Error(ErrorKind::Io, Where{kLibrary, 0, ""},
                    fmt::format("cannot open OpenBLAS ({}): install libopenblas0-openmp "
                                "(scripts/install-deps.sh --runtime)",
                                why ? why : "not found"));
    }
    lib.sgemm           = symbol<decltype(&cblas_sgemm)>(handle, "cblas_sgemm");
    lib.set_num_threads = symbol<void (*)(int)>(handle, "openblas_set_num_threads");
    lib.get_num_threads = symbol<int (*)()>(handle, "openblas_get_num_threads");
    // The OpenMP build's runtime (libgomp, loaded with it): what a call on this thread would use.
    lib.threads_on_this_thread = reinterpret_cast<int (*)()>(::dlsym(handle, "omp_get_max_threads"));
    return lib;
}

}  // namespace

std::string preferred_openblas_coretype() {
    return !std::getenv("OPENBLAS_CORETYPE") && has_avx512_skylake_set() ? "SKYLAKEX" : "";
}

const BlasLibrary& BlasLibrary::get() {
    static const BlasLibrary lib = open_library();
    return lib;
}

}  // namespace phasefusion::infer
