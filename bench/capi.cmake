# bench_capi FILE.t3dv [REPS]: per-frame decode time through the C interface (t3dv/t3dv.h) against
# the C++ Decoder it wraps, on the same frames (keyframes cached: a second sequential pass).
add_executable(bench_capi ${CMAKE_CURRENT_SOURCE_DIR}/bench_capi.cpp)
target_link_libraries(bench_capi PRIVATE t3dv::decoder)
# bench_stream FILE.t3dv [--rate MBPS] [--piece BYTES] [--prefetch N]: real-time playback with
# and without keyframe prefetch (per-frame time on the playing thread, p50/p99) and the time to
# the first frame of a throttled push stream (spec/t3dv-format.md §6.4).
add_executable(bench_stream ${CMAKE_CURRENT_SOURCE_DIR}/bench_stream.cpp)
target_link_libraries(bench_stream PRIVATE t3dv::decoder)
