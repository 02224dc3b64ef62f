# Mesh / texture / capture I/O tests (also run under the asan preset).
t3dv_add_test(test_io SOURCES test_io_obj.cpp test_io_ply.cpp test_io_robust.cpp test_io_image.cpp
                      test_io_capture.cpp
              MODULES core mesh io LIBS OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
t3dv_add_test(test_stat_cli SOURCES test_stat_cli.cpp
              MODULES core mesh io LIBS OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
add_dependencies(test_stat_cli t3dv)
