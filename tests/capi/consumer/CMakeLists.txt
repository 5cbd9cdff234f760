# A program of its own that uses the installed libphasefusion (tests/capi/installed_example_test.sh).
cmake_minimum_required(VERSION 3.25)
project(phasefusion_consumer LANGUAGES C CXX)
find_package(PhaseFusion 0.1 REQUIRED)
add_executable(walk_shared ${PF_EXAMPLE})
target_link_libraries(walk_shared PRIVATE PhaseFusion::phasefusion)
add_executable(walk_static ${PF_EXAMPLE})
target_link_libraries(walk_static PRIVATE PhaseFusion::phasefusion_static)
set_target_properties(walk_shared walk_static PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
