# bench_dictionary_sweep: tau sweep (classes, purity, skim ratios) and recognition (train seed 1,
# recognise seed 2) on small synth captures with the real aMRG/SIM; analyses cached in the build.
if(TARGET t3dv_synth AND TARGET t3dv_topology)
  add_executable(bench_dictionary_sweep ${CMAKE_CURRENT_SOURCE_DIR}/bench_dictionary_sweep.cpp)
  t3dv_link_modules(bench_dictionary_sweep core mesh io synth topology analysis dictionary)
  target_link_libraries(bench_dictionary_sweep PRIVATE TBB::tbb)
  target_compile_definitions(bench_dictionary_sweep PRIVATE
    T3DV_BENCH_CACHE="${CMAKE_BINARY_DIR}/bench_cache")
endif()
