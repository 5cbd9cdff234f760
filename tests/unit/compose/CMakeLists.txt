# Composition plans (torch-free): the time grid of phase repetition.
pf_add_test_executable(test_compose unit time_grid_test.cpp)
target_link_libraries(test_compose PRIVATE pf_compose)
