t3dv_module(io SOURCES file_util.cpp DEPS t3dv_core t3dv_mesh)
