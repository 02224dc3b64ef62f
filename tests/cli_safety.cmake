# No command destroys its input or leaves half an output: the tool's output/input checks,
# option validators, staged multi-file outputs and bad-input errors (test_cli_safety), and the
# temporary files of writes in progress under signals (test_temp_files).
t3dv_add_test(test_cli_safety SOURCES test_cli_safety.cpp MODULES core)
add_dependencies(test_cli_safety t3dv)
t3dv_add_test(test_temp_files SOURCES test_temp_files.cpp MODULES core mesh container io
              LIBS PkgConfig::XXHASH OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
