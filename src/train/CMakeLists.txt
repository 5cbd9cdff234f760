# Data-parallel training. The launcher (launcher variables, --nproc) is torch-free; the process
# group and the gradient all-reduce use libtorch's c10d with Gloo (Debian's libtorch ships it; the
# Gloo headers come from libgloo-dev).
add_library(pf_train_launch STATIC rank_launcher.cpp)
target_link_libraries(pf_train_launch PUBLIC pf_core)
pf_set_warnings(pf_train_launch)

if(PF_WITH_TORCH)
    add_library(pf_train STATIC distributed.cpp)
    target_link_libraries(pf_train PUBLIC pf_train_launch)
    pf_use_torch(pf_train)
    pf_set_warnings(pf_train)
endif()
