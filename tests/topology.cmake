t3dv_add_test(test_topology SOURCES test_topology.cpp MODULES core mesh io topology)
t3dv_add_test(test_topology_file SOURCES test_topology_file.cpp MODULES core mesh io topology)
