# The installed package works for a consumer project (CMake config and pkg-config). Sanitizer
# builds are skipped: their static libraries need the sanitizer runtime in the consumer too.
if(NOT T3DV_SANITIZE)
  add_test(NAME install.consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.consumer PROPERTIES LABELS "install" TIMEOUT 300)
endif()

# The decoder library holds no encoder, recognizer or writer code (nm on this build's archive).
add_test(NAME install.decoder_symbols
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_decoder_symbols.sh
                 $<TARGET_FILE:t3dv_lib_decoder> static)
# The check's control: the full library (encoder, writer, recognizer) must fail it.
add_test(NAME install.decoder_symbols_control
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_decoder_symbols.sh
                 $<TARGET_FILE:t3dv_lib_codec> static)
set_tests_properties(install.decoder_symbols PROPERTIES LABELS "install" TIMEOUT 60)
set_tests_properties(install.decoder_symbols_control PROPERTIES LABELS "install" TIMEOUT 60
                     WILL_FAIL TRUE)
# The decoder-only shared package (tests/consumer/run_decoder.sh): its own build of the decoder
# (T3DV_BUILD_ENCODER=OFF, BUILD_SHARED_LIBS=ON), exports, SOVERSION, ABI baseline, install, and
# a C99 consumer by CMake package and pkg-config decoding the conformance vectors. Release only
# (the asan preset excludes the label), as it compiles the decoder a second time.
if(NOT T3DV_SANITIZE)
  add_test(NAME install.decoder_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_decoder.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/decoder_package)
  set_tests_properties(install.decoder_package PROPERTIES LABELS "install" TIMEOUT 600)
endif()
# The decoder built with clang and -DT3DV_SIMD=OFF passes the conformance suite (the scalar
# paths are bit-identical to the SIMD ones; tests/consumer/run_decoder_portable.sh).
if(NOT T3DV_SANITIZE)
  add_test(NAME install.decoder_portable
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_decoder_portable.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/decoder_portable)
  set_tests_properties(install.decoder_portable PROPERTIES LABELS "install" TIMEOUT 600)
endif()
