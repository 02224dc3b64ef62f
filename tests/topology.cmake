t3dv_add_test(test_topology SOURCES test_topology.cpp MODULES core mesh io topology)
t3dv_add_test(test_topology_file SOURCES test_topology_file.cpp
              MODULES core mesh io topology analysis)
# On the sample capture (t3dv/internal/synth.h); 30k-triangle frames as calibrated (spec/topology.md §6).
if(TARGET t3dv_synth)
  t3dv_add_test(test_topology_sample SOURCES test_topology_sample.cpp
                MODULES core mesh io synth topology LABELS slow)
  target_compile_definitions(test_topology_sample PRIVATE T3DV_SAMPLE_TRIANGLES=30000)
endif()
t3dv_add_test(test_topology_cli SOURCES test_topology_cli.cpp MODULES core mesh io
              LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_topology_cli t3dv)
