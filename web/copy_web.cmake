# Run at build time by web/CMakeLists.txt: PF_WEB_SRC (web/) -> PF_WEB_OUT (build/web), then touch
# PF_WEB_STAMP. The output folder is rebuilt from scratch so a file deleted from web/ is not served
# (but for the browser build's folders, below).
set(_three "${PF_WEB_SRC}/node_modules/three")
foreach(_f build/three.module.js build/three.core.js LICENSE)
    if(NOT EXISTS "${_three}/${_f}")
        message(FATAL_ERROR "web: ${_three}/${_f} is missing: the viewer needs three.js from npm. "
                            "Run scripts/install-deps.sh (it runs `npm ci` in web/), or `cd web && npm ci`.")
    endif()
endforeach()
# wasm/ and models/ are the browser build's (`make wasm`, cmake/pf_wasm.cmake): kept, so that a
# rebuilt viewer keeps its static mode.
file(GLOB _old LIST_DIRECTORIES true "${PF_WEB_OUT}/*")
list(FILTER _old EXCLUDE REGEX "/(wasm|models)$")
if(_old)
    file(REMOVE_RECURSE ${_old})
endif()
file(GLOB _pages "${PF_WEB_SRC}/*.html" "${PF_WEB_SRC}/*.css")
file(COPY ${_pages} DESTINATION "${PF_WEB_OUT}")
file(COPY "${PF_WEB_SRC}/js" DESTINATION "${PF_WEB_OUT}" FILES_MATCHING PATTERN "*.js")
file(COPY "${_three}/build/three.module.js" "${_three}/build/three.core.js" DESTINATION "${PF_WEB_OUT}/vendor")
file(COPY_FILE "${_three}/LICENSE" "${PF_WEB_OUT}/vendor/three.LICENSE")
file(TOUCH "${PF_WEB_STAMP}")
