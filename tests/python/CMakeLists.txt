# The Python module (python/, issue 32) under ctest: tests/python/phasefusion_test.py, one ctest entry
# per TestCase, run with the interpreter python/CMakeLists.txt found (PF_PYTHON: one with numpy)
# against build/python and the library the build made, with build/phasefusion as the reference.
# Not in a sanitizer build: an ASan/TSan libphasefusion cannot load into an uninstrumented python3
# ("ASan runtime does not come first"); the C API's own tests run there, these in the release build.
if(PF_SANITIZE)
    return()
endif()
set(pf_python_test ${CMAKE_CURRENT_SOURCE_DIR}/phasefusion_test.py)
set(pf_python_exe "${PF_PYTHON}")
if(NOT pf_python_exe)
    set(pf_python_exe python3-with-numpy-not-found)  # ctest then says it cannot run it
endif()
set(pf_python_cases LayoutTest ContractTest ThreadTest CLIEqualityTest ErrorTest ProgressTest ModuleCLITest DocTest
                    InstallTest)
set(pf_python_env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1 PF_CLI=$<TARGET_FILE:phasefusion>
                  PF_SOURCE_DIR=${PROJECT_SOURCE_DIR} PF_BINARY_DIR=${PROJECT_BINARY_DIR} PF_CC=${CMAKE_C_COMPILER})
foreach(case IN LISTS pf_python_cases)
    string(REGEX REPLACE "Test$" "" name ${case})
    string(TOLOWER ${name} name)
    add_test(NAME python.${name} COMMAND ${pf_python_exe} ${pf_python_test} -v ${case})
    set_tests_properties(python.${name} PROPERTIES
        LABELS python
        TIMEOUT 300
        ENVIRONMENT "${pf_python_env}"
        ENVIRONMENT_MODIFICATION "PHASEFUSION_LIBRARY=unset:;PHASEFUSION_MODEL=unset:")
endforeach()
# The install test installs the whole build into a temporary prefix: not beside another test that
# could be writing build outputs.
set_tests_properties(python.install PROPERTIES RUN_SERIAL ON)
