# bench_subdiv_gate: the issue #6 subdivision experiment (decode, subdivide, measure).
if(TARGET t3dv_codec)
  add_executable(bench_subdiv_gate ${CMAKE_CURRENT_SOURCE_DIR}/bench_subdiv_gate.cpp)
  target_link_libraries(bench_subdiv_gate PRIVATE t3dv::codec CLI11::CLI11 zstd::libzstd_shared)
endif()
