# bench_capi FILE.t3dv [REPS]: per-frame decode time through the C interface (t3dv/t3dv.h) against
# the C++ Decoder it wraps, on the same frames (keyframes cached: a second sequential pass).
add_executable(bench_capi ${CMAKE_CURRENT_SOURCE_DIR}/bench_capi.cpp)
target_link_libraries(bench_capi PRIVATE t3dv::decoder)
