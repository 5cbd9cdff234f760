# The CLIP text tower (against torch's own encode_text on a tiny archive that
# tests/fixtures/make_clip_fixture.py builds at test time), its loader and the feature cache.
if(PF_WITH_TORCH)
    pf_add_test_executable(test_text_torch unit
        clip_fixture.cpp
        clip_text_encoder_test.cpp
        clip_text_model_test.cpp
        text_feature_cache_test.cpp)
    target_link_libraries(test_text_torch PRIVATE pf_clip)
    target_compile_definitions(test_text_torch PRIVATE PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    pf_use_torch(test_text_torch)
endif()
