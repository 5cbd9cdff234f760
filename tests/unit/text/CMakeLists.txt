# The CLIP tokenizer and its text clean-up (torch-free): golden ids from openai/CLIP, ftfy and
# html.unescape behaviour, vocabulary errors.
pf_add_test_executable(test_text unit
    clip_golden_test.cpp
    clip_tokenizer_test.cpp
    prompt_bounds_test.cpp
    text_clean_test.cpp)
target_link_libraries(test_text PRIVATE pf_text_tokenizer)
