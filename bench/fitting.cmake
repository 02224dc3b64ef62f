# bench_fitting: skin binding, SurfaceTarget build, node-transform fit per default sample frame.
if(TARGET t3dv_synth AND TARGET t3dv_fitting)
  add_executable(bench_fitting ${CMAKE_CURRENT_SOURCE_DIR}/bench_fitting.cpp)
  t3dv_link_modules(bench_fitting core mesh io synth container dictionary codec topology fitting)
  target_link_libraries(bench_fitting PRIVATE draco::draco zstd::libzstd_shared PkgConfig::XXHASH)
endif()
