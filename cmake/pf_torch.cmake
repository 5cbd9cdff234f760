# Debian's libtorch (or a CUDA build found through Torch_DIR). Targets that need it call
# pf_use_torch(); everything below phase/ stays torch-free and builds in a fraction of a second.
find_package(Torch REQUIRED)
find_package(OpenMP REQUIRED)

function(pf_use_torch target)
    target_link_libraries(${target} PRIVATE torch OpenMP::OpenMP_CXX)
    if(PF_USE_PCH)
        if(NOT TARGET pf_torch_pch)
            add_library(pf_torch_pch STATIC ${PROJECT_SOURCE_DIR}/cmake/torch_pch.cpp)
            target_link_libraries(pf_torch_pch PRIVATE torch OpenMP::OpenMP_CXX)
            # Same flags as the users of the PCH, or g++ refuses it (-Winvalid-pch).
            pf_set_warnings(pf_torch_pch)
            target_precompile_headers(pf_torch_pch PRIVATE <torch/torch.h>)
        endif()
        target_precompile_headers(${target} REUSE_FROM pf_torch_pch)
    endif()
endfunction()
