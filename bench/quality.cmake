# bench_quality: the voxel-grid metric on a 30k-triangle pair, single-threaded.
add_executable(bench_quality ${CMAKE_CURRENT_SOURCE_DIR}/bench_quality.cpp)
t3dv_link_modules(bench_quality core mesh io synth quality)
target_include_directories(bench_quality PRIVATE ${PROJECT_SOURCE_DIR}/tests)
