# The encoder and decoder end to end on small synth captures. The property tests that encode the
# capture several times are `slow` (not run under the sanitizers).
set(T3DV_ENCODER_TEST_MODULES
    core mesh container codec io synth quality topology analysis dictionary fitting encoder)
t3dv_add_test(test_encoder SOURCES test_encoder.cpp MODULES ${T3DV_ENCODER_TEST_MODULES})
t3dv_add_test(test_encoder_properties SOURCES test_encoder_properties.cpp
              MODULES ${T3DV_ENCODER_TEST_MODULES} LABELS slow)
t3dv_add_test(test_encoder_derived SOURCES test_encoder_derived.cpp
              MODULES ${T3DV_ENCODER_TEST_MODULES} transcode LABELS slow)
# The keyframe merge's decision rules, against a stand-in fit (internal encoder header).
t3dv_add_test(test_keyframe_merge SOURCES test_keyframe_merge.cpp
              MODULES ${T3DV_ENCODER_TEST_MODULES})
target_include_directories(test_keyframe_merge PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/encoder)
# Refinement and the tail guard's decision rules, against a stand-in fit.
t3dv_add_test(test_segment_trials SOURCES test_segment_trials.cpp
              MODULES ${T3DV_ENCODER_TEST_MODULES})
target_include_directories(test_segment_trials PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/encoder)
# The encoder's per-frame cache (internal encoder header).
t3dv_add_test(test_frame_cache SOURCES test_frame_cache.cpp MODULES core)
target_include_directories(test_frame_cache PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/encoder)
# Keyframe simplification (internal encoder header): the bound, UVs, seams and borders.
t3dv_add_test(test_keyframe_simplify SOURCES test_keyframe_simplify.cpp
              MODULES ${T3DV_ENCODER_TEST_MODULES})
target_include_directories(test_keyframe_simplify PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/encoder)
