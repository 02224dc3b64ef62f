# bench_dictionary: dictionary learning on 7,500 frames with a synthetic oracle whose
# dissimilarity costs ~20 us (the cost of a real SIM call), single-threaded.
add_executable(bench_dictionary ${CMAKE_CURRENT_SOURCE_DIR}/bench_dictionary.cpp)
t3dv_link_modules(bench_dictionary core mesh dictionary)
target_include_directories(bench_dictionary PRIVATE ${PROJECT_SOURCE_DIR}/tests)
