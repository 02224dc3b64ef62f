t3dv_module(core SOURCES status.cpp temp_files.cpp)
