# The viewer end to end (issue 20): viewer_test.mjs starts `phasefusion serve --port 0` itself and
# drives web/ in Debian's headless Chromium through playwright-core (web/node_modules). `serve`
# needs libtorch, so a torch-free build (the ASan preset) has no browser test.
# PF_VIEWER_SCREENSHOT=docs/viewer.png ctest -R browser also refreshes the picture in docs/.
if(PF_WITH_TORCH)
    add_test(NAME browser.viewer
             COMMAND ${PF_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs --binary $<TARGET_FILE:phasefusion>
                     --out ${CMAKE_CURRENT_BINARY_DIR}/viewer)
    set_tests_properties(browser.viewer PROPERTIES LABELS browser TIMEOUT 180)
endif()

# The viewer's static mode (issue 32): static_test.mjs serves build/web from a plain file server of its
# own (no phasefusion process) and checks window.phasefusion.generate in the WebAssembly builds
# against this build's CLI. It needs the browser build in build/web/wasm (`make wasm`, run by `make
# test`), which writes beside the release build's viewer only: other build folders have no test.
if(NOT PF_SANITIZE AND PROJECT_BINARY_DIR STREQUAL "${PROJECT_SOURCE_DIR}/build")
    add_test(NAME browser.static
             COMMAND ${PF_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/static_test.mjs --binary $<TARGET_FILE:phasefusion>
                     --web-dir ${PROJECT_BINARY_DIR}/web --out ${CMAKE_CURRENT_BINARY_DIR}/static)
    set_tests_properties(browser.static PROPERTIES LABELS browser TIMEOUT 240)
endif()

# Drawing a path in the viewer (issue 33): path_test.mjs starts `phasefusion serve --port 0` like
# viewer_test.mjs, draws a path by mouse clicks on the floor, generates along it and checks the root
# stays near it. PF_VIEWER_PATH_SCREENSHOT=docs/figures/viewer_path.png ctest -R browser.path
# refreshes the picture in docs/.
if(PF_WITH_TORCH)
    add_test(NAME browser.path
             COMMAND ${PF_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/path_test.mjs --binary $<TARGET_FILE:phasefusion>
                     --out ${CMAKE_CURRENT_BINARY_DIR}/path)
    set_tests_properties(browser.path PROPERTIES LABELS browser TIMEOUT 180)
endif()
