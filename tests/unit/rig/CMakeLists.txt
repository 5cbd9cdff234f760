pf_add_test_executable(test_rig unit
    foot_contacts_test.cpp
    foot_locking_test.cpp
    keyframe_warp_test.cpp
    path_following_test.cpp
    rigid_fit_test.cpp
    two_bone_ik_test.cpp)
target_link_libraries(test_rig PRIVATE pf_rig pf_motion)
