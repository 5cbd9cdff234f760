pf_add_test_executable(test_data unit
    dataset_merge_test.cpp
    dataset_texts_test.cpp
    feature_stats_test.cpp
    importer_test.cpp
    label_captions_test.cpp
    splits_test.cpp)
target_link_libraries(test_data PRIVATE pf_data)
