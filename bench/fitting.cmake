# bench_fitting: skin binding, SurfaceTarget build, node-transform fit per default sample frame.
if(TARGET t3dv_synth AND TARGET t3dv_fitting)
  add_executable(bench_fitting ${CMAKE_CURRENT_SOURCE_DIR}/bench_fitting.cpp)
  t3dv_link_modules(bench_fitting core mesh io synth container dictionary codec topology fitting)
  target_link_libraries(bench_fitting PRIVATE draco::draco zstd::libzstd_shared PkgConfig::XXHASH)
endif()
# bench_derived_keyframe: what keyframes derived from the decoder's state would cost (issue 23).
if(TARGET t3dv_fitting AND TARGET t3dv_quality)
  add_executable(bench_derived_keyframe ${CMAKE_CURRENT_SOURCE_DIR}/bench_derived_keyframe.cpp)
  # The displacement fit is the encoder's (keyframe_derive.h, an internal encoder header).
  target_include_directories(bench_derived_keyframe
                             PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/encoder)
  target_link_libraries(bench_derived_keyframe PRIVATE t3dv::codec CLI11::CLI11
                                               zstd::libzstd_shared)
endif()
