# The Python module `phasefusion` (python/phasefusion: ctypes + numpy over libphasefusion,
# docs/library.md). The build copies it to build/python/phasefusion (so PYTHONPATH=build/python
# imports it from the build tree) with _location.py naming the built library; `cmake --install`
# puts it under PREFIX/${PF_PYTHON_INSTALL_DIR} with _location.py naming the installed one.
# Pure Python: nothing is compiled, and the module needs no Python headers.
include(GNUInstallDirs)

# The interpreter the tests run: the first of python3 on PATH and Debian's /usr/bin/python3 that has
# numpy (a pyenv or venv python3 on PATH often has none; Debian's gets it from python3-numpy).
if(NOT PF_PYTHON)
    find_package(Python3 COMPONENTS Interpreter QUIET)
    set(pf_python_found "")
    foreach(candidate IN ITEMS ${Python3_EXECUTABLE} /usr/bin/python3)
        if(EXISTS "${candidate}")
            execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE pf_numpy_rc
                            OUTPUT_QUIET ERROR_QUIET)
            if(pf_numpy_rc EQUAL 0)
                set(pf_python_found "${candidate}")
                break()
            endif()
        endif()
    endforeach()
    if(pf_python_found)
        set(PF_PYTHON "${pf_python_found}" CACHE FILEPATH "Python 3 with numpy: runs the Python module's tests")
    else()
        message(WARNING "No python3 with numpy found (apt-get install python3-numpy): the Python tests will "
                        "fail until PF_PYTHON names one")
    endif()
endif()

# Where `cmake --install` puts the package, relative to the prefix: lib/python3.X/dist-packages on
# Debian (on sys.path for the prefixes /usr and /usr/local), lib/python3.X/site-packages elsewhere.
# The module finds the library from there as ../../../<libdir>, or by _location.py.
if(NOT PF_PYTHON_INSTALL_DIR)
    set(pf_python_dir "lib/python3/dist-packages")
    if(PF_PYTHON)
        execute_process(COMMAND "${PF_PYTHON}" -c "import sys; \
k = 'dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; \
print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], k))"
                        OUTPUT_VARIABLE pf_python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
    endif()
    set(PF_PYTHON_INSTALL_DIR "${pf_python_dir}" CACHE STRING
        "Where cmake --install puts the phasefusion Python package, relative to the prefix")
endif()

set(pf_python_sources __init__.py __main__.py _errors.py _files.py _lib.py _model.py _motion.py _numpy.py)
set(pf_python_build_dir ${PROJECT_BINARY_DIR}/python/phasefusion)
set(pf_python_outputs "")
foreach(f IN LISTS pf_python_sources)
    add_custom_command(OUTPUT ${pf_python_build_dir}/${f}
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/phasefusion/${f}
                               ${pf_python_build_dir}/${f}
                       DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phasefusion/${f}
                       COMMENT "python/phasefusion/${f} -> build/python" VERBATIM)
    list(APPEND pf_python_outputs ${pf_python_build_dir}/${f})
endforeach()
# The built library's path, written at generate time (the name the dynamic linker would use, its
# SONAME link beside it, so that a rebuild with a new minor version keeps working).
file(GENERATE OUTPUT ${pf_python_build_dir}/_location.py
     CONTENT "# Written by python/CMakeLists.txt: the libphasefusion this build made.
LIBRARY = \"$<TARGET_SONAME_FILE:phasefusion_shared>\"
")
add_custom_target(pf_python ALL DEPENDS ${pf_python_outputs})
add_dependencies(pf_python phasefusion_shared)

install(DIRECTORY phasefusion/ DESTINATION ${PF_PYTHON_INSTALL_DIR}/phasefusion
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE PATTERN "_location.py" EXCLUDE)
# _location.py for the installed copy, naming PREFIX/<libdir>/libphasefusion.so.0 with the prefix
# of the install itself (cmake --install --prefix P may differ from the configured one).
configure_file(install_location.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/install_location.cmake @ONLY)
install(SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/install_location.cmake)
