# Evaluation metrics on joint positions (torch-free): jerk, joins, loop seams, root speed, skating.
pf_add_test_executable(test_eval_motion unit motion_smoothness_test.cpp)
target_link_libraries(test_eval_motion PRIVATE pf_eval_motion)
