# Precompiled third-party headers for the torch-free targets. nlohmann/json, fmt and CLI11 are
# header libraries that every CLI file includes: CLI11 alone costs about 10 s per translation unit
# on this 2-core machine, the biggest part of building `phasefusion` from scratch (`make demo`,
# docs/runtime.md). One PCH each, reused by every target with the same flags (g++ checks them and
# falls back to the plain headers otherwise).
function(pf_use_pch target kind)
    if(NOT PF_USE_PCH)
        return()
    endif()
    set(carrier pf_pch_${kind})
    if(NOT TARGET ${carrier})
        add_library(${carrier} STATIC ${PROJECT_SOURCE_DIR}/cmake/pch_carrier.cpp)
        target_link_libraries(${carrier} PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
        set(headers <nlohmann/json.hpp> <fmt/format.h> <filesystem> <string> <vector>)
        if(kind STREQUAL "cli")
            target_link_libraries(${carrier} PRIVATE CLI11::CLI11)
            list(APPEND headers <CLI/CLI.hpp>)
        endif()
        # Same flags as the users of the PCH, or g++ refuses it (-Winvalid-pch).
        pf_set_warnings(${carrier})
        target_precompile_headers(${carrier} PRIVATE ${headers})
    endif()
    target_precompile_headers(${target} REUSE_FROM ${carrier})
endfunction()
