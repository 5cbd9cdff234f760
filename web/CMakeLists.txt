# The viewer `phasefusion serve` serves at / (docs/serve.md): the page and its ES modules, plus
# three.js from web/node_modules (npm ci, scripts/install-deps.sh), copied into
# ${PROJECT_BINARY_DIR}/web. No bundler and no CDN: index.html's import map points "three" at the
# copied vendor/three.module.js. The top-level CMakeLists.txt gives this folder its own binary dir
# (web-cmake/), so CMake's own files never land in the served folder.
set(PF_WEB_OUT "${PROJECT_BINARY_DIR}/web")  # where `serve` looks by default (web/ beside the binary)

file(GLOB PF_WEB_SOURCES CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/*.html" "${CMAKE_CURRENT_SOURCE_DIR}/*.css"
     "${CMAKE_CURRENT_SOURCE_DIR}/js/*.js")
set(_stamp "${CMAKE_CURRENT_BINARY_DIR}/web.stamp")
# three's files are listed as dependencies only when present: a missing node_modules must reach
# copy_web.cmake, which says what to run, instead of Ninja's "missing and no known rule".
set(_three_files "")
foreach(_f package-lock.json node_modules/three/build/three.module.js node_modules/three/build/three.core.js)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_f}")
        list(APPEND _three_files "${CMAKE_CURRENT_SOURCE_DIR}/${_f}")
    endif()
endforeach()
add_custom_command(
    OUTPUT "${_stamp}"
    COMMAND ${CMAKE_COMMAND} -DPF_WEB_SRC=${CMAKE_CURRENT_SOURCE_DIR} -DPF_WEB_OUT=${PF_WEB_OUT}
            -DPF_WEB_STAMP=${_stamp} -P ${CMAKE_CURRENT_SOURCE_DIR}/copy_web.cmake
    DEPENDS ${PF_WEB_SOURCES} ${_three_files} ${CMAKE_CURRENT_SOURCE_DIR}/copy_web.cmake
    COMMENT "Copying the viewer and three.js into ${PF_WEB_OUT}"
    VERBATIM)
add_custom_target(pf_web ALL DEPENDS "${_stamp}")
# `make demo` builds only the phasefusion target; its `serve` needs the page beside it. (The
# top-level CMakeLists.txt adds this folder after apps/phasefusion, so the target exists here.)
if(TARGET phasefusion)
    add_dependencies(phasefusion pf_web)
endif()
