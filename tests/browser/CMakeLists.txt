# The viewer end to end (issue 20): viewer_test.mjs starts `phasefusion serve --port 0` itself and
# drives web/ in Debian's headless Chromium through playwright-core (web/node_modules). `serve`
# needs libtorch, so a torch-free build (the ASan preset) has no browser test.
# PF_VIEWER_SCREENSHOT=docs/viewer.png ctest -R browser also refreshes the picture in docs/.
if(PF_WITH_TORCH)
    # Node.js comes with npm (scripts/install-deps.sh); without it ctest reports the missing program.
    find_program(PF_NODE node)
    if(NOT PF_NODE)
        set(PF_NODE node)
    endif()
    add_test(NAME browser.viewer
             COMMAND ${PF_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs --binary $<TARGET_FILE:phasefusion>
                     --out ${CMAKE_CURRENT_BINARY_DIR}/viewer)
    set_tests_properties(browser.viewer PROPERTIES LABELS browser TIMEOUT 180)
endif()
