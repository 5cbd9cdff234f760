add_library(pf_core STATIC
    atomic_file.cpp
    cancel.cpp
    config_json.cpp
    error.cpp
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
