// The module's own export beside the C API: which variant the page loaded (it reports it, and the
// browser test checks that a SIMD-capable browser got the SIMD build).
#include <emscripten/emscripten.h>

extern "C" EMSCRIPTEN_KEEPALIVE int pf_wasm_simd(void) {
#ifdef __wasm_simd128__
    return 1;
#else
    return 0;
#endif
}
