# bench_synth: per-frame generation at the default size (single thread) and whole-capture
# writing with 1 and 2 threads.
add_executable(bench_synth ${CMAKE_CURRENT_SOURCE_DIR}/bench_synth.cpp)
t3dv_link_modules(bench_synth core mesh io synth)
target_link_libraries(bench_synth PRIVATE TBB::tbb OpenImageIO::OpenImageIO)
