# Benchmarks run on demand (never from ctest) and print their figures; see bench/README.md.
# Each is declared in bench/<name>.cmake.
file(GLOB T3DV_BENCH_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT T3DV_BENCH_FRAGMENTS)
foreach(f ${T3DV_BENCH_FRAGMENTS})
  include(${f})
endforeach()
