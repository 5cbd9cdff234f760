# libphasefusion (include/phasefusion.h, docs/library.md): the C API over the torch-free pipeline, as
# a shared library with a SONAME and as one static archive, both made of the same objects: the C
# API's and every torch-free library generation needs (the closure of pf_api_request below).
add_library(pf_capi OBJECT c_api_request.cpp c_api_result.cpp c_api_status.cpp library_location.cpp
                           phasefusion.cpp)
target_include_directories(pf_capi PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(pf_capi PUBLIC pf_api_request pf_generate pf_version)
target_compile_definitions(pf_capi PRIVATE PF_BUILDING_LIBRARY)
pf_set_warnings(pf_capi)

if(EMSCRIPTEN)
    return()  # the browser build links pf_capi into its own module (web/)
endif()

# The static libraries below pf_capi, found by walking their link libraries: one list, so that a
# library added to the pipeline is in libphasefusion without a second edit here.
function(pf_static_closure target out)
    set(seen ${${out}})
    get_target_property(libs ${target} LINK_LIBRARIES)
    if(NOT libs)
        set(libs "")
    endif()
    foreach(lib IN LISTS libs)
        if(TARGET ${lib} AND lib MATCHES "^pf_" AND NOT lib IN_LIST seen)
            get_target_property(type ${lib} TYPE)
            if(type STREQUAL "STATIC_LIBRARY")
                list(APPEND seen ${lib})
                pf_static_closure(${lib} seen)
            endif()
        endif()
    endforeach()
    set(${out} ${seen} PARENT_SCOPE)
endfunction()
set(pf_capi_closure "")
pf_static_closure(pf_capi pf_capi_closure)
set(pf_capi_objects $<TARGET_OBJECTS:pf_capi>)
foreach(lib IN LISTS pf_capi_closure)
    # -fno-semantic-interposition: PIC without it forbids inlining one global function into another
    # (the version script below hides them all anyway), which the CLI sharing these objects would pay.
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
    list(APPEND pf_capi_objects $<TARGET_OBJECTS:${lib}>)
endforeach()
set_target_properties(pf_capi PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(pf_capi PRIVATE -fno-semantic-interposition)
# What those libraries link outside the project: the archive's users link the same.
set(pf_capi_external_libs fmt::fmt ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS})
find_package(ZLIB REQUIRED)

add_library(phasefusion_shared SHARED ${pf_capi_objects})
set_target_properties(phasefusion_shared PROPERTIES
    OUTPUT_NAME phasefusion
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
    LINKER_LANGUAGE CXX)
# Only pf_* leaves the library: the project's C++ symbols (and fmt's inline ones) stay inside, so
# two libraries built from different versions never bind to each other's functions.
target_link_options(phasefusion_shared PRIVATE
    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/phasefusion.map" "LINKER:--exclude-libs,ALL"
    "LINKER:-z,defs")
set_property(TARGET phasefusion_shared APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phasefusion.map)
target_link_libraries(phasefusion_shared PRIVATE ${pf_capi_external_libs})
target_include_directories(phasefusion_shared INTERFACE ${PROJECT_SOURCE_DIR}/include)

add_library(phasefusion_static STATIC ${pf_capi_objects})
set_target_properties(phasefusion_static PROPERTIES
    OUTPUT_NAME phasefusion ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} LINKER_LANGUAGE CXX)
target_link_libraries(phasefusion_static INTERFACE ${pf_capi_external_libs})
target_include_directories(phasefusion_static INTERFACE ${PROJECT_SOURCE_DIR}/include)

# cmake --install: the libraries, the header, the bundled model where pf_model_load(NULL) looks,
# a pkg-config file and a CMake package (find_package(PhaseFusion)).
include(GNUInstallDirs)
install(TARGETS phasefusion_shared LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS phasefusion_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/phasefusion.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/models/phasefusion-default.pfb OPTIONAL
        DESTINATION ${CMAKE_INSTALL_DATADIR}/phasefusion/models)
file(RELATIVE_PATH PF_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(phasefusion.pc.in ${PROJECT_BINARY_DIR}/phasefusion.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/phasefusion.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
include(CMakePackageConfigHelpers)
configure_package_config_file(PhaseFusionConfig.cmake.in ${PROJECT_BINARY_DIR}/PhaseFusionConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/PhaseFusion
                              PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/PhaseFusionConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/PhaseFusionConfig.cmake ${PROJECT_BINARY_DIR}/PhaseFusionConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/PhaseFusion)
