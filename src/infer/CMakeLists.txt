# The torch-free runtime for generation: the built-in text encoder, the denoiser with guidance,
# DDIM/DDPM and the PAE decoder on plain C++ with OpenBLAS. The samplers' noise generator is its
# own library so the libtorch samplers share it without linking BLAS.
add_library(pf_random STATIC normal_rng.cpp)
target_link_libraries(pf_random PUBLIC pf_core)
pf_set_warnings(pf_random)

# Debian's OpenBLAS runtime package ships no pkg-config file or unversioned link; the CBLAS header
# is the reference one (libblas-dev), the symbols OpenBLAS's.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS QUIET IMPORTED_TARGET openblas)
if(OPENBLAS_FOUND)
    set(PF_BLAS_TARGET PkgConfig::OPENBLAS)
else()
    find_library(PF_OPENBLAS_LIBRARY NAMES openblas libopenblas.so.0 REQUIRED)
    find_path(PF_CBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas x86_64-linux-gnu REQUIRED)
    add_library(pf_openblas INTERFACE)
    target_link_libraries(pf_openblas INTERFACE ${PF_OPENBLAS_LIBRARY})
    target_include_directories(pf_openblas SYSTEM INTERFACE ${PF_CBLAS_INCLUDE_DIR})
    set(PF_BLAS_TARGET pf_openblas)
endif()

add_library(pf_infer STATIC
    dense_ops.cpp
    denoiser.cpp
    infer_model.cpp
    pae_decoder.cpp
    phase_sampler.cpp
    text_encoder.cpp
    transformer_layer.cpp
    weights.cpp)
target_link_libraries(pf_infer PUBLIC pf_random pf_diffusion_config pf_text_words pf_io pf_core
                               PRIVATE ${PF_BLAS_TARGET})
pf_set_warnings(pf_infer)
