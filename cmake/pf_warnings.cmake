# Warnings for our own targets only; imported targets (torch) stay -isystem and quiet.
function(pf_set_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                             -Wno-sign-conversion -Wnon-virtual-dtor
                                             $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                                             # wasm32: cmake/pf_wasm.cmake says why
                                             $<$<PLATFORM_ID:Emscripten>:-Wno-shorten-64-to-32>)
    if(PF_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
    endif()
endfunction()
