# CLI tests run build/phasefusion as a child process (exit codes, error lines, no partial output).
pf_add_test_executable(test_cli cli cli_test.cpp cli_import_test.cpp cli_run.cpp resource_bounds_test.cpp
                       tokenize_bounds_test.cpp)
add_dependencies(test_cli phasefusion)
target_sources(test_cli PRIVATE cli_tokenize_test.cpp)
target_sources(test_cli PRIVATE cli_metrics_test.cpp)
# The torch-free front end and its hand-over to phasefusion-torch (issue 19).
target_sources(test_cli PRIVATE cli_front_end_test.cpp)
# The clean-up stage with the bundled model and its --no-cleanup reference (issue 29).
target_sources(test_cli PRIVATE cleanup_test.cpp)
# Paths, arrival and key poses through generate (issue 33).
target_sources(test_cli PRIVATE control_test.cpp)
target_compile_definitions(test_cli PRIVATE PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_cli PRIVATE PF_PHASEFUSION_EXE="$<TARGET_FILE:phasefusion>")
target_link_libraries(test_cli PRIVATE pf_io)
if(PF_WITH_TORCH)
    # The training commands run in phasefusion-torch, which phasefusion starts.
    add_dependencies(test_cli phasefusion-torch)
    target_compile_definitions(test_cli PRIVATE PF_TORCH_EXE="$<TARGET_FILE:phasefusion-torch>")
    target_sources(test_cli PRIVATE train_fixture.cpp train_pae_test.cpp train_kill_resume_test.cpp
                                    sample_bounds_test.cpp)
endif()
# encode-text runs on the tiny CLIP archive that tests/fixtures/make_clip_fixture.py builds.
if(PF_WITH_TORCH)
    target_sources(test_cli PRIVATE cli_encode_text_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/text_torch/clip_fixture.cpp)
endif()
# train-diffusion kill/resume and sample, on a tiny PAE trained in the test.
if(PF_WITH_TORCH)
    target_sources(test_cli PRIVATE train_diffusion_test.cpp generate_test.cpp generation_fixture.cpp)
    # evaluate (issue 18) and eval-diffusion, eval-generate, eval-compose: their real rows on
    # constructed clips whose metrics are worked out by hand (constructed_motion.h).
    target_sources(test_cli PRIVATE evaluate_test.cpp eval_commands_test.cpp constructed_motion.cpp)
    target_link_libraries(test_cli PRIVATE pf_data pf_eval_motion)
endif()
# Data-parallel train-pae and train-diffusion (2 ranks over loopback, issue 21).
if(PF_WITH_TORCH)
    target_sources(test_cli PRIVATE train_distributed_test.cpp)
endif()
# scripts/convert_guo_evaluator.py against GuoEvaluator::load, on tests/fixtures/guo_evaluator_reference.py.
# Its own executable: the only torch TU here, so test_cli stays free of libtorch and its PCH.
if(PF_WITH_TORCH)
    pf_add_test_executable(test_guo_converter cli guo_converter_test.cpp)
    target_link_libraries(test_guo_converter PRIVATE pf_eval_guo pf_io)
    target_compile_definitions(test_guo_converter PRIVATE PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    pf_use_torch(test_guo_converter)
endif()
# `generate -o OUT.glb` and `export -o OUT.glb` through Khronos' glTF validator (web/node_modules),
# and the .glb posed against the .json joints of the same request.
add_test(NAME cli.gltf_validator
         COMMAND ${PF_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validate.mjs --binary $<TARGET_FILE:phasefusion>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
set_tests_properties(cli.gltf_validator PROPERTIES LABELS cli TIMEOUT 120)
