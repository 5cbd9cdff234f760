# The request bodies' parser alone (no HTTP): the C API's pf_generate_json and the browser build
# read POST /v1/generate's body with it.
add_library(pf_api_request STATIC api_request.cpp work_budget.cpp)
target_link_libraries(pf_api_request PUBLIC pf_generate pf_compose pf_core)
pf_set_warnings(pf_api_request)
if(EMSCRIPTEN)
    return()  # the browser has no server; it reads request bodies only
endif()

# `phasefusion serve`: the HTTP API (docs/serve.md) on cpp-httplib (Debian's libcpp-httplib-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(pf_serve STATIC api_server.cpp connection_gate.cpp gated_http_server.cpp
                            generation_worker.cpp http_error.cpp job_queue.cpp motion_stream.cpp
                            server_metrics.cpp static_files.cpp stream_registry.cpp)
target_link_libraries(pf_serve PUBLIC pf_api_request pf_generate PkgConfig::CPP_HTTPLIB Threads::Threads)
pf_set_warnings(pf_serve)
