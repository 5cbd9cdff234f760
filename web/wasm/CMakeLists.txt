# The WebAssembly module of the viewer's static mode (cmake/pf_wasm.cmake): the C API (pf_capi) and
# everything below it, linked into phasefusion-<variant>.{js,wasm} in PF_WEB_DIR/wasm. The JS glue
# is a factory (MODULARIZE) that web/js/generate_worker.js calls inside a Web Worker.
set(_name phasefusion-${_pf_wasm_variant})
add_executable(${_name} wasm_entry.cpp)
target_link_libraries(${_name} PRIVATE pf_capi)
pf_set_warnings(${_name})
set(_exports _pf_model_load _pf_model_free _pf_model_name _pf_generate_json _pf_result_file_default
             _pf_result_free _pf_result_frames _pf_last_error _pf_version _malloc _free)
list(JOIN _exports "," _exports)
target_link_options(${_name} PRIVATE
    -O3
    --no-entry
    -sMODULARIZE=1
    -sEXPORT_NAME=createPhaseFusion
    # A worker (the page's) or node (the module's own check, web/wasm/README.md); never the page
    # itself, which must not block while a motion is made.
    -sENVIRONMENT=worker,node
    -sALLOW_MEMORY_GROWTH=1
    # The model file in MEMFS (16 MB), its bytes read once more and the weights: about 60 MB.
    -sINITIAL_MEMORY=96MB
    -sEXPORTED_FUNCTIONS=${_exports}
    -sEXPORTED_RUNTIME_METHODS=FS,UTF8ToString,stringToUTF8,lengthBytesUTF8,getValue,HEAPU8)
set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PF_WEB_DIR}/wasm")

# The bundled model beside the module, fetched once by the page.
add_custom_command(
    OUTPUT "${PF_WEB_DIR}/models/phasefusion-default.pfb"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PROJECT_SOURCE_DIR}/models/phasefusion-default.pfb"
            "${PF_WEB_DIR}/models/phasefusion-default.pfb"
    DEPENDS "${PROJECT_SOURCE_DIR}/models/phasefusion-default.pfb"
    COMMENT "Copying the bundled model into ${PF_WEB_DIR}/models"
    VERBATIM)
add_custom_target(pf_web_model ALL DEPENDS "${PF_WEB_DIR}/models/phasefusion-default.pfb")
