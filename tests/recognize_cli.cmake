# t3dv recognize / find / describe with .t3da and .t3dv models (the .t3dv written here).
t3dv_add_test(test_recognize_cli SOURCES test_recognize_cli.cpp
  MODULES core mesh io topology analysis dictionary container codec
  LIBS nlohmann_json::nlohmann_json PkgConfig::XXHASH)
add_dependencies(test_recognize_cli t3dv)
# The same commands on a .t3dv written by `t3dv encode` (synth -> analyze -> encode).
t3dv_add_test(test_recognize_e2e SOURCES test_recognize_e2e.cpp
  MODULES core LIBS nlohmann_json::nlohmann_json LABELS slow)
add_dependencies(test_recognize_e2e t3dv)
