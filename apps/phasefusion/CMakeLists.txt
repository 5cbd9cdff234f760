# The driver both executables share: the command table, global flags, errors and exit codes.
add_library(pf_cli_driver STATIC cli_driver.cpp command_list.cpp)
target_include_directories(pf_cli_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pf_cli_driver PUBLIC pf_core pf_version CLI11::CLI11)
pf_set_warnings(pf_cli_driver)

# `phasefusion`: never links libtorch (issue 19). Generation (src/infer) and the data tools run
# here; the training commands in phasefusion-torch, serve in phasefusion-serve beside it (command.h).
add_executable(phasefusion
    main.cpp
    commands.cpp
    companion_executable.cpp
    cmd_export.cpp
    cmd_features.cpp
    cmd_generate.cpp
    cmd_import.cpp
    cmd_info.cpp
    cmd_merge.cpp
    cmd_metrics.cpp
    cmd_plot_loss.cpp
    cmd_recover.cpp
    cmd_render.cpp
    cmd_sample.cpp
    cmd_tokenize.cpp)
target_link_libraries(phasefusion PRIVATE pf_cli_driver pf_data pf_plot pf_text_tokenizer pf_model_file
                                          pf_eval_metrics pf_generate)
pf_set_warnings(phasefusion)

# `phasefusion-serve`: the HTTP server (cpp-httplib, which loads OpenSSL and Brotli).
add_executable(phasefusion-serve serve_main.cpp serve_commands.cpp cmd_serve.cpp)
target_link_libraries(phasefusion-serve PRIVATE pf_cli_driver pf_model_file pf_serve)
pf_set_warnings(phasefusion-serve)
set_target_properties(phasefusion-serve PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# `phasefusion serve` needs it; it builds in seconds and needs no other package.
add_dependencies(phasefusion phasefusion-serve)

# `phasefusion-torch`: the commands that train or evaluate on libtorch.
if(PF_WITH_TORCH)
    add_executable(phasefusion-torch
        torch_main.cpp
        torch_commands.cpp
        cmd_ablate_pae.cpp cmd_recon.cpp cmd_segments.cpp cmd_train_pae.cpp
        # CLIP's text tower: encode-text checks a user's archive.
        cmd_encode_text.cpp
        # The diffusion commands (paper 3.3, 3.4); sample for models with a CLIP text encoder.
        cmd_eval_diffusion.cpp cmd_sample.cpp cmd_train_diffusion.cpp
        # Text to motion with a model file (src/model).
        cmd_eval_compose.cpp cmd_eval_generate.cpp cmd_evaluate.cpp cmd_pack_model.cpp
        # Guo et al. 2022's text-motion matching evaluator, trained on a dataset folder.
        cmd_train_evaluator.cpp)
    target_link_libraries(phasefusion-torch PRIVATE pf_cli_driver pf_plot pf_phase pf_clip pf_diffusion pf_model pf_eval
                                                    pf_eval_guo pf_io)
    target_compile_definitions(phasefusion-torch PRIVATE PF_HAVE_TORCH=1)
    pf_set_warnings(phasefusion-torch)
    set_target_properties(phasefusion-torch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
# README's commands run build/phasefusion: keep the binary at the top of the build folder.
set_target_properties(phasefusion PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The CLI files are short, but each compiles CLI11 (header-only) at -O3, 8 s on an idle core: in
# batches of 8 they compile it once a batch. A clean `make demo` build: 3 min 50 s -> 2 min 35 s
# (docs/runtime.md). The libraries stay one file a unit (their file-local names would clash).
set_target_properties(phasefusion phasefusion-serve pf_cli_driver PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
