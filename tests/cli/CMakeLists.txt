# CLI tests run build/phasefusion as a child process (exit codes, error lines, no partial output).
pf_add_test_executable(test_cli cli cli_test.cpp cli_import_test.cpp cli_run.cpp train_pae_test.cpp)
add_dependencies(test_cli phasefusion)
target_compile_definitions(test_cli PRIVATE PF_PHASEFUSION_EXE="$<TARGET_FILE:phasefusion>")
target_link_libraries(test_cli PRIVATE pf_io)
