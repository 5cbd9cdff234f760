if(PF_WITH_TORCH)
    # Checks the BLAS libtorch really calls (the generic libblas resolved through alternatives) and
    # what it delivers on this machine's threads. Prints one JSON object.
    add_executable(bench_torch_blas torch_blas_bench.cpp)
    target_link_libraries(bench_torch_blas PRIVATE pf_core)
    pf_use_torch(bench_torch_blas)
    pf_set_warnings(bench_torch_blas)
endif()

if(PF_WITH_TORCH)
    add_executable(bench_pae pae_bench.cpp)
    target_link_libraries(bench_pae PRIVATE pf_phase pf_core)
    pf_use_torch(bench_pae)
    pf_set_warnings(bench_pae)
endif()

if(PF_WITH_TORCH)
    # Diffusion sampling latency, paper and CPU configurations; prints one JSON object per case.
    add_executable(bench_diffusion diffusion_bench.cpp)
    target_link_libraries(bench_diffusion PRIVATE pf_diffusion pf_core)
    pf_use_torch(bench_diffusion)
    pf_set_warnings(bench_diffusion)
endif()

if(PF_WITH_TORCH)
    # Text-to-motion latency with the bundled model, 196 and 1960 frames; one JSON object per case.
    add_executable(bench_generate generate_bench.cpp)
    target_link_libraries(bench_generate PRIVATE pf_model pf_io pf_core)
    pf_use_torch(bench_generate)
    pf_set_warnings(bench_generate)
endif()

if(PF_WITH_TORCH)
    # The torch-free runtime beside libtorch: per-stage times, both configurations, exactness; JSON.
    add_executable(bench_runtime runtime_bench.cpp)
    target_link_libraries(bench_runtime PRIVATE pf_model pf_infer pf_diffusion pf_io pf_core)
    pf_use_torch(bench_runtime)
    pf_set_warnings(bench_runtime)
endif()

if(PF_WITH_TORCH)
    # Load on `phasefusion serve` (docs/serve.md): mixed and malformed requests at several
    # concurrencies, then 196-frame generations; one JSON object.
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
    add_executable(bench_serve serve_bench.cpp)
    target_link_libraries(bench_serve PRIVATE PkgConfig::CPP_HTTPLIB Threads::Threads)
    pf_set_warnings(bench_serve)
endif()

# The clean-up stage, raw against cleaned motion of the bundled model; one JSON object. Torch-free.
add_executable(bench_cleanup cleanup_bench.cpp)
target_link_libraries(bench_cleanup PRIVATE pf_generate pf_eval_motion pf_rig pf_core)
pf_set_warnings(bench_cleanup)

# The pictures of docs/cleanup.md (toe height and speed, raw and cleaned, beside a real walk).
add_executable(cleanup_figures cleanup_figures.cpp)
target_link_libraries(cleanup_figures PRIVATE pf_generate pf_plot pf_io pf_core)
pf_set_warnings(cleanup_figures)

# The C API (libphasefusion.so) against the pipeline linked in, 196 frames; one JSON object.
add_executable(bench_capi capi_bench.cpp)
target_link_libraries(bench_capi PRIVATE phasefusion_shared pf_generate pf_core)
pf_set_warnings(bench_capi)

# Paths and keyframes (issue 33): docs/control.md's tables and pictures.
add_executable(bench_control control_bench.cpp)
target_link_libraries(bench_control PRIVATE pf_generate pf_eval_motion pf_rig pf_plot pf_io pf_core PkgConfig::CAIRO)
pf_set_warnings(bench_control)
