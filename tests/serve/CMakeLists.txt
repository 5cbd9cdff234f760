# `phasefusion serve` end to end: a server on a free loopback port, started as a child process.
if(PF_WITH_TORCH)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
    pf_add_test_executable(test_serve serve serve_api_test.cpp server_process.cpp ../cli/cli_run.cpp)
    add_dependencies(test_serve phasefusion)
    target_compile_definitions(test_serve PRIVATE PF_PHASEFUSION_EXE="$<TARGET_FILE:phasefusion>"
                                                  PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(test_serve PRIVATE PkgConfig::CPP_HTTPLIB Threads::Threads)
endif()
