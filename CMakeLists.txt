cmake_minimum_required(VERSION 3.25)
project(phasefusion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PF_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(PF_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
set(PF_WITH_TORCH ON CACHE STRING "Build the parts that need libtorch: ON, OFF, or AUTO (where it is installed)")
option(PF_USE_PCH "Precompile <torch/torch.h> for torch targets (624 MB PCH, 3.8 s instead of 11 s a TU)" ON)
option(PF_WERROR "Treat warnings as errors" OFF)
option(PHASEFUSION_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(PF_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

find_program(PF_CCACHE ccache)
if(PF_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${PF_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(pf_warnings)
include(pf_sanitizers)
# AUTO (`make demo`: generation needs no libtorch) becomes ON or OFF here; the plain variable
# shadows the cache entry for the rest of the configure.
if(PF_WITH_TORCH STREQUAL "AUTO")
    find_package(Torch QUIET CONFIG)
    if(Torch_FOUND)
        set(PF_WITH_TORCH ON)
    else()
        set(PF_WITH_TORCH OFF)
    endif()
    message(STATUS "PF_WITH_TORCH=AUTO: ${PF_WITH_TORCH}")
endif()
if(PF_WITH_TORCH)
    include(pf_torch)
endif()

find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The tests and benchmarks read ../shared beside the repository, never a copy inside it.
set(PF_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The read-only shared/ folder (data, golden)")

add_subdirectory(src/core)
add_subdirectory(src/motion)
add_subdirectory(src/io)
add_subdirectory(src/data)
add_subdirectory(src/phase)
# Below phase/ in the layers (phase/ and diffusion/ link it), added after it so that the torch PCH
# target stays where phase/ creates it.
add_subdirectory(src/train)
add_subdirectory(src/text)
add_subdirectory(src/diffusion)
add_subdirectory(src/infer)
add_subdirectory(src/compose)
add_subdirectory(src/rig)
add_subdirectory(src/model)
add_subdirectory(src/eval)
add_subdirectory(src/serve)
add_subdirectory(apps/phasefusion)
# The viewer (web/: page + three.js) -> build/web, which `serve` serves at /. Its own binary dir,
# so that CMake's files stay out of the served folder.
add_subdirectory(web ${PROJECT_BINARY_DIR}/web-cmake)

if(PF_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(PF_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(PHASEFUSION_FUZZ)
    add_subdirectory(fuzz)
endif()
