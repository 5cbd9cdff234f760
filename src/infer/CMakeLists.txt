# The torch-free runtime for generation: the built-in text encoder, the denoiser with guidance,
# DDIM/DDPM and the PAE decoder on plain C++ with OpenBLAS. The samplers' noise generator is its
# own library so the libtorch samplers share it without linking BLAS.
add_library(pf_random STATIC normal_rng.cpp)
target_link_libraries(pf_random PUBLIC pf_core)
pf_set_warnings(pf_random)

# OpenBLAS is opened at run time (blas_library.h), not linked: only the CBLAS header is needed here,
# the reference one (libblas-dev); the library (libopenblas0-openmp) must exist to run. The browser
# build has no BLAS: blas_builtin.cpp and the declarations in wasm/cblas.h stand in for it.
add_library(pf_openblas_header INTERFACE)
if(EMSCRIPTEN)
    set(PF_BLAS_SOURCE blas_builtin.cpp)
    target_include_directories(pf_openblas_header INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/wasm)
else()
    set(PF_BLAS_SOURCE blas_library.cpp)
    find_path(PF_CBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas x86_64-linux-gnu REQUIRED)
    find_library(PF_OPENBLAS_LIBRARY NAMES libopenblas.so.0 openblas REQUIRED)
    target_include_directories(pf_openblas_header SYSTEM INTERFACE ${PF_CBLAS_INCLUDE_DIR})
    target_link_libraries(pf_openblas_header INTERFACE ${CMAKE_DL_LIBS})
endif()

add_library(pf_infer STATIC
    ${PF_BLAS_SOURCE}
    dense_ops.cpp
    compute_threads.cpp
    denoiser.cpp
    infer_model.cpp
    packed_matrix.cpp
    pae_decoder.cpp
    phase_sampler.cpp
    text_encoder.cpp
    transformer_layer.cpp
    weights.cpp)
target_link_libraries(pf_infer PUBLIC pf_random pf_diffusion_config pf_text_words pf_io pf_core
                               PRIVATE pf_openblas_header)
pf_set_warnings(pf_infer)
