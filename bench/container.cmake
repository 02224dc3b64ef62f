# bench_container: writing, opening, random access and full verification of a 30-minute file
# (45,000 frames at 25 fps, 100 keyframes of 200 kB, a 300 B transform and a 1 kB residual
# record per frame), single-threaded.
add_executable(bench_container ${CMAKE_CURRENT_SOURCE_DIR}/bench_container.cpp)
t3dv_link_modules(bench_container core container)
target_link_libraries(bench_container PRIVATE PkgConfig::XXHASH)
target_include_directories(bench_container PRIVATE ${PROJECT_SOURCE_DIR}/tests)
