pf_add_test_executable(test_core unit atomic_file_test.cpp config_json_test.cpp error_test.cpp parse_test.cpp
                       sha256_test.cpp strict_json_test.cpp)
