add_library(pf_io STATIC
    motion_npy.cpp
    npy.cpp)
target_link_libraries(pf_io PUBLIC pf_motion)
pf_set_warnings(pf_io)
