# Guo et al. 2022's evaluator networks (state names and shapes of golden README section 4, a
# hand-written GRU, the evaluator file) and its trainer on a tiny dataset.
if(PF_WITH_TORCH)
    pf_add_test_executable(test_eval_torch unit guo_evaluator_test.cpp evaluator_trainer_test.cpp)
    target_link_libraries(test_eval_torch PRIVATE pf_eval_guo pf_io)
    pf_use_torch(test_eval_torch)
endif()
