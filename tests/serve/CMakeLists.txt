# The server, in both suites (it needs no libtorch): its parts in-process (serve_parts_test), the
# ApiServer in-process with workers that fail or stall on demand (serve_faults_test), and
# `phasefusion serve` end to end as a child process (serve_api_test).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(pf_serve_test_support STATIC fake_worker.cpp server_process.cpp sse_events.cpp ../cli/cli_run.cpp)
target_include_directories(pf_serve_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(pf_serve_test_support PUBLIC pf_serve pf_test_support GTest::gtest PkgConfig::CPP_HTTPLIB
                                                   Threads::Threads)
target_compile_definitions(pf_serve_test_support PUBLIC PF_PHASEFUSION_EXE="$<TARGET_FILE:phasefusion>"
                                                        PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pf_set_warnings(pf_serve_test_support)

pf_add_test_executable(test_serve_parts serve serve_parts_test.cpp)
target_link_libraries(test_serve_parts PRIVATE pf_serve_test_support)

pf_add_test_executable(test_serve_faults serve serve_faults_test.cpp)
target_link_libraries(test_serve_faults PRIVATE pf_serve_test_support)

pf_add_test_executable(test_serve serve serve_api_test.cpp)
add_dependencies(test_serve phasefusion phasefusion-serve)
target_link_libraries(test_serve PRIVATE pf_serve_test_support)
