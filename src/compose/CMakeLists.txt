# Composition (paper 3.4): plans over phase parameters and time grids, no sampler. Torch-free.
add_library(pf_compose STATIC time_grid.cpp timeline.cpp frame_clock.cpp phase_mix.cpp repeat_plan.cpp
                              root_motion.cpp)
# nlohmann_json comes through pf_core (timeline files are JSON).
target_link_libraries(pf_compose PUBLIC pf_motion pf_core)
pf_set_warnings(pf_compose)
