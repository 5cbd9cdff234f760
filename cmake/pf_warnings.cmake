# Warnings for our own targets only; imported targets (torch) stay -isystem and quiet.
function(pf_set_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                             -Wno-sign-conversion -Wnon-virtual-dtor
                                             $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
    if(PF_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
    endif()
endfunction()
