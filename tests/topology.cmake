t3dv_add_test(test_topology SOURCES test_topology.cpp MODULES core mesh topology)
