# Torch-free phase code: frequencies, the reference phase signal (eq. 2, 3) and segments (eq. 1).
add_library(pf_phase_signal STATIC
    frequency_set.cpp
    phase_signal.cpp
    segments.cpp)
target_link_libraries(pf_phase_signal PUBLIC pf_motion)
pf_set_warnings(pf_phase_signal)

# Diagnostic plots (io/distance_plot) need cairo; the library lives here so src/io stays cairo-free.
# GLOBAL: the tests read the PNGs back with cairo from another directory.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
add_library(pf_plot STATIC ${PROJECT_SOURCE_DIR}/src/io/cairo_canvas.cpp ${PROJECT_SOURCE_DIR}/src/io/distance_plot.cpp ${PROJECT_SOURCE_DIR}/src/io/line_plot.cpp ${PROJECT_SOURCE_DIR}/src/io/pose_strip.cpp)
target_link_libraries(pf_plot PUBLIC pf_io PRIVATE PkgConfig::CAIRO)
pf_set_warnings(pf_plot)

# The autoencoders (paper 3.2) and their trainer: libtorch. Headers that name torch types are
# included only by phase/ sources; pae_trainer.h and pae_config.h are torch-free for the CLI.
if(PF_WITH_TORCH)
    add_library(pf_phase STATIC
        pae_config.cpp
        pae_data.cpp
        pae_model.cpp
        pae_model_file.cpp
        pae_trainer.cpp
        phase_codec.cpp
        torch_hml.cpp)
    target_link_libraries(pf_phase PUBLIC pf_phase_signal pf_data)
    target_link_libraries(pf_phase PUBLIC pf_train)  # data-parallel training (src/train)
    pf_use_torch(pf_phase)
    pf_set_warnings(pf_phase)
endif()
