# The residual layer's level-1 subdivision: topology, arithmetic and RESD midpoint block
# (test_subdivision), and end to end through the encoder and decoder (test_subdivision_codec).
t3dv_add_test(test_subdivision SOURCES test_subdivision.cpp
              MODULES core mesh container dictionary codec)
t3dv_add_test(test_subdivision_codec SOURCES test_subdivision_codec.cpp
              MODULES core mesh container codec io synth quality topology analysis dictionary
                      fitting encoder transcode)
