# The independent Python decoder (conformance/pydecoder/, written from spec/ alone) on a format
# 2.0 file with derived keyframes (spec/t3dv-format-2.md), which the frozen 1.0 vectors cannot
# hold: a synth capture (24 frames, dance / spin / jump) encoded with --derive-keyframes must say
# 2.0 with a KDRV chunk, and frame 0, the last frame and every frame whose keyframe is derived
# decode bit-identically with `t3dv decode` and the Python decoder (canonical bytes and normals,
# as conformance/run compares them; tests/check_pydecoder_derived.py). Labelled slow and
# conformance: it encodes, and the asan preset excludes both labels.
add_test(NAME pydecoder_derived
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_pydecoder_derived.py
                 $<TARGET_FILE:t3dv> ${CMAKE_BINARY_DIR}/pydecoder_derived)
set_tests_properties(pydecoder_derived PROPERTIES LABELS "slow;conformance" TIMEOUT 900)
