add_library(pf_io STATIC
    bundle_file.cpp
    float16.cpp
    motion_json.cpp
    bvh_reader.cpp
    bvh_writer.cpp
    gltf_writer.cpp
    joints_to_bvh.cpp
    label_tsv.cpp
    motion_npy.cpp
    npy.cpp
    rig_map.cpp)
# zlib for the CRC-32 of bundle entries (the same checksum, several bytes per step); emscripten's
# zlib is a port it downloads, so the browser build uses the table CRC in bundle_file.cpp instead.
target_link_libraries(pf_io PUBLIC pf_motion)
if(NOT EMSCRIPTEN)
    find_package(ZLIB REQUIRED)
    target_link_libraries(pf_io PRIVATE ZLIB::ZLIB)
endif()
pf_set_warnings(pf_io)
