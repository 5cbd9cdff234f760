add_library(pf_data INTERFACE)
target_link_libraries(pf_data INTERFACE pf_io)
