# Composition plans (torch-free): the time grid of phase repetition, timeline files.
pf_add_test_executable(test_compose unit time_grid_test.cpp timeline_test.cpp frame_clock_test.cpp phase_mix_test.cpp
                       repeat_plan_test.cpp
                       root_motion_test.cpp)
target_link_libraries(test_compose PRIVATE pf_compose pf_phase_signal)
