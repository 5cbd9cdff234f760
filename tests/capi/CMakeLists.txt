# libphasefusion through its C API only (issue 32): the header as C99, the docs' C example, and the
# library against the CLI's files for the same requests. Linked to the shared library alone, as an
# embedding program is.
enable_language(C)

add_library(pf_capi_header_c99 OBJECT header_c99.c)
target_include_directories(pf_capi_header_c99 PRIVATE ${PROJECT_SOURCE_DIR}/include)
set_target_properties(pf_capi_header_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(pf_capi_header_c99 PRIVATE -Wall -Wextra -pedantic-errors -Werror)

add_executable(example_generate_walk ${PROJECT_SOURCE_DIR}/docs/examples/generate_walk.c)
set_target_properties(example_generate_walk PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(example_generate_walk PRIVATE -Wall -Wextra -pedantic-errors -Werror)
target_link_libraries(example_generate_walk PRIVATE phasefusion_shared)

pf_add_test_executable(test_capi capi capi_test.cpp capi_abi_test.cpp ${PROJECT_SOURCE_DIR}/tests/cli/cli_run.cpp)
target_sources(test_capi PRIVATE $<TARGET_OBJECTS:pf_capi_header_c99>)
target_link_libraries(test_capi PRIVATE phasefusion_shared nlohmann_json::nlohmann_json)
add_dependencies(test_capi phasefusion example_generate_walk)
target_compile_definitions(test_capi PRIVATE PF_PHASEFUSION_EXE="$<TARGET_FILE:phasefusion>"
                                             PF_EXAMPLE_EXE="$<TARGET_FILE:example_generate_walk>"
                                             PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Not in a sanitizer build: the installed example is an uninstrumented program, which cannot load an
# instrumented libphasefusion; test_capi above runs the library under ASan.
if(PF_SANITIZE)
    return()
endif()
# cmake --install into a temporary prefix, then the docs' example built against the installed files
# three ways (pkg-config, find_package shared, find_package static) and run.
add_test(NAME capi.installed_example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/installed_example_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR}/docs/examples/generate_walk.c ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
set_tests_properties(capi.installed_example PROPERTIES LABELS capi TIMEOUT 300 RUN_SERIAL ON)
