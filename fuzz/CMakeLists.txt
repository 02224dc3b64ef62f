# libFuzzer targets (configure with -DT3DV_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ in a build
# directory of its own; see fuzz/README.md). Each links only the modules it exercises.
set(T3DV_FUZZ_TARGETS fuzz_container_open fuzz_texture_chunk fuzz_keyframe_chunk
                      fuzz_dictionary_chunk fuzz_decode fuzz_codec_records fuzz_stream)
foreach(t ${T3DV_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  t3dv_link_modules(${t} core mesh container dictionary codec)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_all DEPENDS ${T3DV_FUZZ_TARGETS})
