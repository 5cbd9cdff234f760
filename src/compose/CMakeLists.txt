# Composition (paper 3.4): plans over phase parameters and time grids, no sampler. Torch-free.
add_library(pf_compose STATIC time_grid.cpp)
target_link_libraries(pf_compose PUBLIC pf_core)
pf_set_warnings(pf_compose)
