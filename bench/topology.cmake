# bench_topology: μ + aMRG per frame beside Draco's encode, SIM per pair, analysis throughput.
if(TARGET t3dv_synth AND TARGET t3dv_codec)
add_executable(bench_topology ${CMAKE_CURRENT_SOURCE_DIR}/bench_topology.cpp)
t3dv_link_modules(bench_topology core mesh io synth container dictionary codec topology
                  analysis)
target_link_libraries(bench_topology PRIVATE draco::draco)
endif()
