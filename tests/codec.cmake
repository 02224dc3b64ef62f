t3dv_add_test(test_codec_primitives
  SOURCES test_rigid_transform.cpp test_skinning.cpp test_keyframe_codec.cpp
  MODULES core mesh container dictionary codec)
t3dv_add_test(test_codec_payloads
  SOURCES test_codec_payloads.cpp test_derived_keyframe.cpp
  MODULES core mesh container dictionary codec)
