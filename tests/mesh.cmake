t3dv_add_test(test_mesh SOURCES test_mesh.cpp test_status.cpp MODULES core mesh)
