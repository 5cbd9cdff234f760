pf_add_test_executable(test_motion unit
    euler_test.cpp
    hml_features_test.cpp
    hml_layout_test.cpp
    hml_mirror_test.cpp
    quaternion_test.cpp
    resample_test.cpp
    skeleton_hierarchy_test.cpp)
target_link_libraries(test_motion PRIVATE pf_motion pf_io)
