# The torch-free runtime (src/infer): its own checks without libtorch, and its agreement with the
# libtorch path (needs both).
pf_add_test_executable(test_infer unit infer_runtime_test.cpp)
target_link_libraries(test_infer PRIVATE pf_generate pf_infer)

if(PF_WITH_TORCH)
    pf_add_test_executable(test_infer_exactness unit infer_exactness_test.cpp)
    target_link_libraries(test_infer_exactness PRIVATE pf_model pf_infer pf_phase pf_diffusion)
    # The golden joints of tests/fixtures/two_segment_30fps.
    target_compile_definitions(test_infer_exactness PRIVATE PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    pf_use_torch(test_infer_exactness)
endif()
