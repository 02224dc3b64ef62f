# The conformance suite (conformance/README.md): the runner drives a decoder's command line over
# the frozen vectors in conformance/vectors/ and the profile-limits vector it builds at test
# time. Once against `t3dv decode`, once against the independent Python decoder written from
# spec/ alone (conformance/pydecoder/). Debian's /usr/bin/python3 with python3-numpy,
# python3-xxhash, python3-zstandard and the draco tools (tools/setup.sh).
set(T3DV_CONFORMANCE_DIR ${PROJECT_SOURCE_DIR}/conformance)
add_test(NAME conformance_t3dv
         COMMAND /usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/run --decoder
                 "$<TARGET_FILE:t3dv> decode {in} --frames {frame} -o {out} -q -j1 --normals [--skim {skim}]")
add_test(NAME conformance_pydecoder
         COMMAND /usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/run --decoder
                 "/usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/pydecoder/t3dv_decode.py {in} {frame} {out} [--skim {skim}]")
# The C interface's example (examples/decode_frame.c) as a third decoder command line.
add_test(NAME conformance_c_api
         COMMAND /usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/run --decoder
                 "$<TARGET_FILE:t3dv_c_decode> {in} {frame} {out} [--skim {skim}]")
add_test(NAME conformance_selftest COMMAND /usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/selftest)
set_tests_properties(conformance_t3dv conformance_pydecoder conformance_c_api conformance_selftest
                     PROPERTIES LABELS conformance TIMEOUT 900)
# The mutation harness (conformance/mutants/): every mutant of the Python decoder, each breaking
# one rule of spec/, must fail the suite on its default check frames (score 100 %).
add_test(NAME conformance_mutants
         COMMAND /usr/bin/python3 ${T3DV_CONFORMANCE_DIR}/mutants/run --jobs 2)
set_tests_properties(conformance_mutants PROPERTIES LABELS "conformance;mutants" TIMEOUT 900)
