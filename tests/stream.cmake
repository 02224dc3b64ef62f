# Push streams (spec/t3dv-format.md §6.4): readiness against an independent oracle on every
# conformance vector, byte by byte on the faststart one, the stream's failures, the C
# interface's push functions and keyframe prefetch.
t3dv_add_test(test_stream
  SOURCES test_stream.cpp
  MODULES core mesh container dictionary codec capi)
# The C example as a streaming decoder: every vector through the push interface, 4096 bytes at
# a time (and, release only, one byte at a time except the profile-limits vector).
add_test(NAME conformance_c_api_stream
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/conformance/run --all --decoder
                 "$<TARGET_FILE:t3dv_c_decode> {in} {frame} {out} [--skim {skim}] --stream 4096")
add_test(NAME conformance_c_api_stream_bytewise
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/conformance/run --no-limits --decoder
                 "$<TARGET_FILE:t3dv_c_decode> {in} {frame} {out} [--skim {skim}] --stream 1")
set_tests_properties(conformance_c_api_stream PROPERTIES LABELS conformance TIMEOUT 900)
set_tests_properties(conformance_c_api_stream_bytewise PROPERTIES LABELS "conformance;slow"
                     TIMEOUT 900)
