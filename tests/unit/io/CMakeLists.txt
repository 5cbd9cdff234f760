pf_add_test_executable(test_io unit
    bundle_file_test.cpp
    bvh_reader_test.cpp
    bvh_writer_test.cpp
    float16_test.cpp
    gltf_writer_test.cpp
    motion_json_test.cpp
    label_tsv_test.cpp
    npy_test.cpp
    rig_map_test.cpp)
target_link_libraries(test_io PRIVATE pf_io)
