# What happens to motion after decoding (DESIGN.md): foot contacts, foot locking, two-bone IK and
# the clean-up stage over one rigid skeleton. Torch-free, below model/.
add_library(pf_rig STATIC
    floor_path.cpp
    foot_contacts.cpp
    keyframe_warp.cpp
    path_following.cpp
    foot_locking.cpp
    motion_cleanup.cpp
    two_bone_ik.cpp)
target_link_libraries(pf_rig PUBLIC pf_motion)
pf_set_warnings(pf_rig)
