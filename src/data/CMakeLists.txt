add_library(pf_data STATIC
    dataset_dir.cpp
    dataset_merge.cpp
    dataset_texts.cpp
    feature_stats.cpp
    importer.cpp
    label_captions.cpp
    motion_source.cpp
    splits.cpp)
target_link_libraries(pf_data PUBLIC pf_io Threads::Threads)
pf_set_warnings(pf_data)
