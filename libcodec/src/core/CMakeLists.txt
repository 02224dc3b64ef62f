# module core: Status and the format's constants (decode side, in t3dv::decoder). core_write:
# the temporary files of every writer and their signal cleanup (POSIX; t3dv::codec only).
t3dv_module(core SOURCES status.cpp)
t3dv_module(core_write EXTENDS core SOURCES temp_files.cpp DEPS t3dv_core)
