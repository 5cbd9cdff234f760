add_library(pf_core STATIC
    atomic_file.cpp
    cancel.cpp
    config_json.cpp
    error.cpp
    float_chars.cpp
    huge_pages.cpp
    log.cpp
    parse.cpp
    progress.cpp
    runtime.cpp
    sha256.cpp
    strict_json.cpp
    training_resume.cpp)
target_include_directories(pf_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pf_core PUBLIC fmt::fmt nlohmann_json::nlohmann_json)
pf_set_warnings(pf_core)

# The version string from git describe (`--version`, every provenance, pf_version()), compiled into
# one file so that a new commit rebuilds only it.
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
add_library(pf_version STATIC ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
