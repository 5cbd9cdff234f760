# The version string from git describe, compiled into one file so a new commit rebuilds only it.
find_package(Git QUIET)
set(PF_GIT_DESCRIBE "${PROJECT_VERSION}")
if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _describe
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
    if(_rc EQUAL 0 AND _describe)
        set(PF_GIT_DESCRIBE "${PROJECT_VERSION}-${_describe}")
    endif()
endif()
configure_file(version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_executable(phasefusion
    main.cpp
    commands.cpp
    cmd_export.cpp
    cmd_features.cpp
    cmd_import.cpp
    cmd_merge.cpp
    cmd_render.cpp
    cmd_info.cpp
    cmd_metrics.cpp
    cmd_plot_loss.cpp
    cmd_recover.cpp
    cmd_tokenize.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(phasefusion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phasefusion PRIVATE pf_data pf_plot pf_text_tokenizer pf_model_file CLI11::CLI11)
target_link_libraries(phasefusion PRIVATE pf_eval_metrics)
# generate runs on the torch-free runtime (src/infer, model/infer_backend.h), with or without torch.
target_sources(phasefusion PRIVATE cmd_generate.cpp)
target_link_libraries(phasefusion PRIVATE pf_generate)
# The PAE commands need libtorch; a torch-free build (sanitizers, fuzzing) has the rest.
if(PF_WITH_TORCH)
    target_sources(phasefusion PRIVATE cmd_ablate_pae.cpp cmd_recon.cpp cmd_segments.cpp cmd_train_pae.cpp)
    target_link_libraries(phasefusion PRIVATE pf_phase)
    target_compile_definitions(phasefusion PRIVATE PF_HAVE_TORCH=1)
    # CLIP's text tower: encode-text checks a user's archive.
    target_sources(phasefusion PRIVATE cmd_encode_text.cpp)
    target_link_libraries(phasefusion PRIVATE pf_clip)
    # The diffusion commands (paper 3.3, 3.4).
    target_sources(phasefusion PRIVATE cmd_eval_diffusion.cpp cmd_sample.cpp cmd_train_diffusion.cpp)
    target_link_libraries(phasefusion PRIVATE pf_diffusion)
    # Text to motion with a model file (src/model).
    target_sources(phasefusion PRIVATE cmd_eval_compose.cpp cmd_eval_generate.cpp cmd_evaluate.cpp cmd_pack_model.cpp)
    target_link_libraries(phasefusion PRIVATE pf_model pf_eval)
    # Guo et al. 2022's text-motion matching evaluator, trained on a dataset folder.
    target_sources(phasefusion PRIVATE cmd_train_evaluator.cpp)
    target_link_libraries(phasefusion PRIVATE pf_eval_guo)
    # The HTTP API (src/serve, docs/serve.md).
    target_sources(phasefusion PRIVATE cmd_serve.cpp)
    target_link_libraries(phasefusion PRIVATE pf_serve)
endif()
pf_set_warnings(phasefusion)
# README's commands run build/phasefusion: keep the binary at the top of the build folder.
set_target_properties(phasefusion PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
