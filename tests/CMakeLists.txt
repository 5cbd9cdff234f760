find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pf_test_support STATIC support/shared_data.cpp support/temp_dir.cpp)
target_include_directories(pf_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(pf_test_support PUBLIC PF_SHARED_DIR="${PF_SHARED_DIR}"
                                                  PF_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(pf_test_support PUBLIC pf_core GTest::gtest)

# One executable per layer: a process start is cheap here without torch, but keeps layers honest.
function(pf_add_test_executable name label)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE pf_test_support GTest::gtest_main)
    pf_set_warnings(${name})
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit/core)
add_subdirectory(unit/motion)
add_subdirectory(unit/io)
add_subdirectory(unit/data)
add_subdirectory(unit/phase)
add_subdirectory(unit/phase_torch)
add_subdirectory(unit/diffusion)
add_subdirectory(unit/text)
add_subdirectory(unit/text_torch)
add_subdirectory(golden)
add_subdirectory(cli)
add_subdirectory(fuzz_replay)
