# The browser build (CMake preset `wasm`, `make wasm`, docs/library.md "In the browser"): the
# torch-free runtime and the C API compiled by Debian's emscripten into one WebAssembly module that
# the viewer's static mode runs in a Web Worker (web/js/generate_worker.js). Included by the
# top-level CMakeLists.txt instead of the native build when the toolchain is emscripten's.
#
# PF_WASM_SIMD picks the variant: ON (preset `wasm`, build-wasm/) compiles every file with
# -msimd128, OFF (preset `wasm-nosimd`, build-wasm/nosimd/) is the fallback for browsers without
# WebAssembly SIMD. Both write phasefusion-{simd,nosimd}.{js,wasm} into PF_WEB_DIR/wasm (build/web
# by default, beside the viewer the native build copies there) and the bundled model into
# PF_WEB_DIR/models.
option(PF_WASM_SIMD "Compile the WebAssembly module with SIMD128" ON)
set(PF_WEB_DIR "${PROJECT_SOURCE_DIR}/build/web" CACHE PATH "The viewer folder the module is written into")

if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()
# Without exceptions enabled, emscripten aborts on the first throw; every error of the library is
# an exception until the C API turns it into a status. JS-based exceptions: Debian's system
# libraries are built for those (libc++-except), not for -fwasm-exceptions.
add_compile_options(-fexceptions)
add_link_options(-fexceptions)
# wasm32's size_t is 32 bits: the 64-bit file offsets and sizes of a bundle narrow to it where the
# reader has already checked them against the bytes in memory (under 4 GiB by construction).
add_compile_options(-Wno-c++11-narrowing)  # and -Wno-shorten-64-to-32 (cmake/pf_warnings.cmake)
if(PF_WASM_SIMD)
    add_compile_options(-msimd128)
    set(_pf_wasm_variant simd)
else()
    set(_pf_wasm_variant nosimd)
endif()
# Debian's emcc runs its JS optimiser under node with `require("acorn")`, which Debian installs in
# /usr/share/nodejs; a node from elsewhere (NodeSource's, on this project's machines) does not look
# there. The linker is the only step that runs node.
set(CMAKE_CXX_LINKER_LAUNCHER ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs)

# fmt (header-only) and nlohmann_json from Debian's /usr/include, through a folder of links to just
# those two: /usr/include itself on the path would put glibc's headers before emscripten's libc.
set(_pf_deps_include "${CMAKE_BINARY_DIR}/deps-include")
file(MAKE_DIRECTORY "${_pf_deps_include}")
foreach(_d fmt nlohmann)
    if(NOT EXISTS "/usr/include/${_d}")
        message(FATAL_ERROR "wasm: /usr/include/${_d} is missing (scripts/install-deps.sh installs it)")
    endif()
    file(CREATE_LINK "/usr/include/${_d}" "${_pf_deps_include}/${_d}" SYMBOLIC)
endforeach()
add_library(fmt::fmt INTERFACE IMPORTED)
target_include_directories(fmt::fmt SYSTEM INTERFACE "${_pf_deps_include}")
target_compile_definitions(fmt::fmt INTERFACE FMT_HEADER_ONLY)
add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
target_include_directories(nlohmann_json::nlohmann_json SYSTEM INTERFACE "${_pf_deps_include}")
# No pthreads in these modules: the runtime runs single-threaded (infer/compute_threads.cpp), and a
# threaded module would need cross-origin isolation headers that a plain static server never sends.
add_library(Threads::Threads INTERFACE IMPORTED)

# The layers generation needs, in the native build's order; each folder's CMakeLists.txt leaves out
# what needs a system library emscripten lacks (OpenBLAS, zlib, cpp-httplib).
set(PF_WITH_TORCH OFF)
add_subdirectory(src/core)
add_subdirectory(src/motion)
add_subdirectory(src/io)
add_subdirectory(src/data)
add_subdirectory(src/diffusion)
add_subdirectory(src/infer)
add_subdirectory(src/compose)
add_subdirectory(src/rig)
add_subdirectory(src/model)
add_subdirectory(src/serve)  # the request parser only (pf_api_request): no HTTP server in a page
if(EXISTS "${PROJECT_SOURCE_DIR}/src/capi/CMakeLists.txt")
    add_subdirectory(src/capi)
endif()
add_subdirectory(web/wasm)
