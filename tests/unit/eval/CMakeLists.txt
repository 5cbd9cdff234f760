# Evaluation metrics on joint positions (torch-free): jerk, joins, loop seams, root speed, skating.
pf_add_test_executable(test_eval_motion unit foot_metrics_test.cpp join_metrics_test.cpp motion_smoothness_test.cpp nearest_clip_test.cpp)
target_link_libraries(test_eval_motion PRIVATE pf_eval_motion)
# Guo et al. 2022 text-to-motion metrics against ../shared/golden/metrics.json (torch-free).
pf_add_test_executable(test_eval_metrics unit text_motion_metrics_test.cpp)
target_link_libraries(test_eval_metrics PRIVATE pf_eval_metrics pf_io)
