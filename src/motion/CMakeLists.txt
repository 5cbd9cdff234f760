add_library(pf_motion STATIC
    euler.cpp
    facing.cpp
    hml_features.cpp
    hml_layout.cpp
    hml_mirror.cpp
    hml_recover.cpp
    hml_skeleton.cpp
    quaternion.cpp
    rigid_fit.cpp
    resample.cpp
    skeleton_hierarchy.cpp)
target_link_libraries(pf_motion PUBLIC pf_core)
pf_set_warnings(pf_motion)
