pf_add_test_executable(test_phase unit
    frequency_set_test.cpp
    phase_signal_test.cpp
    segments_test.cpp
    distance_plot_test.cpp)
target_link_libraries(test_phase PRIVATE pf_phase_signal pf_plot PkgConfig::CAIRO)
