# skim_transcode and `t3dv skim` on a small synth capture encoded at store level 1 (the encode
# is cached per build of the test binary, so the cases share it).
t3dv_add_test(test_skim_transcode SOURCES test_skim_transcode.cpp
  MODULES core mesh container codec io synth quality topology analysis dictionary fitting encoder transcode
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_skim_transcode t3dv)
