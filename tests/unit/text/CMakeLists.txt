# The CLIP tokenizer and its text clean-up (torch-free): golden ids from openai/CLIP, ftfy and
# html.unescape behaviour, vocabulary errors; the built-in encoder's word-vector file reader.
pf_add_test_executable(test_text unit
    clip_golden_test.cpp
    clip_tokenizer_test.cpp
    prompt_bounds_test.cpp
    text_clean_test.cpp
    word_vectors_test.cpp)
target_link_libraries(test_text PRIVATE pf_text_tokenizer pf_text_words)
