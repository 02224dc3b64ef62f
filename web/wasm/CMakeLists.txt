# The decoder library and its C interface compiled to WebAssembly: a separate CMake project,
# configured with emscripten's toolchain by the main build (cmake/t3dvWeb.cmake, an
# ExternalProject), so that the main build keeps its own compiler.
#
# Inputs (cache variables set by the main build):
#   T3DV_WEB_SOURCES      the decoder modules' sources (libcodec/src/{core,...,capi}), without
#                         codec/codec_hooks_library.cpp (Draco and zstd), which web/src/t3dv_web.cpp replaces
#   T3DV_SOURCE_ROOT      the repository
#   T3DV_GENERATED_INCLUDE  the main build's generated headers (t3dv/version.h)
#   T3DV_WEB_OUT          where t3dv_core.js and t3dv_core.wasm go (build/<preset>/web)
cmake_minimum_required(VERSION 3.25)
project(t3dv_wasm LANGUAGES CXX)

if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "web/wasm is built with emscripten's toolchain file")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O3 with link-time optimisation (the hooks and the decoder inline across modules); no -g,
# emscripten's assertions off (its default at -O1 and above, stated for the record).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -flto")
set(CMAKE_EXE_LINKER_FLAGS_RELEASE "-O3 -flto -sASSERTIONS=0")
# WebAssembly SIMD (fixed-width simd128, not relaxed SIMD): the decoder's SSE2 paths compile
# through emscripten's SSE2 headers, whose intrinsics map one to one onto simd128 operations
# with the same IEEE results (add, mul, div, sqrt, compares, shuffles). OFF: the scalar paths
# (T3DV_NO_SIMD), for engines without simd128.
option(T3DV_WASM_SIMD "Build the WebAssembly decoder with simd128 (the SSE2 paths)" ON)

# xxhash.h alone (header-only use), not the host's whole /usr/include.
set(T3DV_WEB_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
file(COPY /usr/include/xxhash.h DESTINATION ${T3DV_WEB_INCLUDE})

add_executable(t3dv_core ${T3DV_WEB_SOURCES} ${T3DV_SOURCE_ROOT}/web/src/t3dv_web.cpp)
target_include_directories(t3dv_core PRIVATE ${T3DV_SOURCE_ROOT}/libcodec/include
                                             ${T3DV_SOURCE_ROOT}/libcodec/src/include
                                             ${T3DV_GENERATED_INCLUDE} ${T3DV_WEB_INCLUDE}
                                             /usr/include/eigen3)
# Bit-exactness: no FMA contraction (WebAssembly has no fused multiply-add without relaxed
# SIMD, which is never enabled), XXH3's scalar code, and Eigen scalar (EIGEN_DONT_VECTORIZE:
# emscripten's -msse2 would otherwise switch on Eigen's SSE paths, which the decoder does not need).
target_compile_definitions(t3dv_core PRIVATE XXH_INLINE_ALL XXH_VECTOR=0 EIGEN_DONT_VECTORIZE)
target_compile_options(t3dv_core PRIVATE -ffp-contract=off -Wall -Wextra
                       -include ${T3DV_SOURCE_ROOT}/web/src/compat.h)
if(T3DV_WASM_SIMD)
  target_compile_options(t3dv_core PRIVATE -msimd128 -msse2)
  target_link_options(t3dv_core PRIVATE -msimd128)
else()
  target_compile_definitions(t3dv_core PRIVATE T3DV_NO_SIMD)
endif()
set(T3DV_WEB_EXPORTS
    _malloc _free _t3dv_decoder_destroy _t3dv_decoder_error _t3dv_decoder_open_memory
    _t3dv_decoder_close _t3dv_frame_count _t3dv_fps _t3dv_get_frame_class _t3dv_get_class_label
    _t3dv_label_text _t3dv_status_name _t3dv_version_string _t3dvw_create _t3dvw_file_info
    _t3dvw_decode _t3dvw_texture _t3dvw_dictionary_info _t3dvw_skim_levels _t3dvw_skim_timeline
    _t3dv_decoder_open_stream _t3dv_decoder_push _t3dv_decoder_push_end _t3dv_frame_ready
    _t3dvw_stream_bytes _t3dv_prefetch)
list(JOIN T3DV_WEB_EXPORTS "," T3DV_WEB_EXPORTS_CSV)
# MODULARIZE without EXPORT_ES6: emscripten 3.1.6's ES6 output refers to __dirname under Node;
# web/t3dv.js loads this glue as text in every environment and hands it the .wasm bytes.
target_link_options(t3dv_core PRIVATE
  -sMODULARIZE=1 -sEXPORT_NAME=createT3dvCore -sENVIRONMENT=web,worker,node
  -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=33554432 -sMAXIMUM_MEMORY=2147483648
  -sEXPORTED_FUNCTIONS=${T3DV_WEB_EXPORTS_CSV}
  -sEXPORTED_RUNTIME_METHODS=UTF8ToString
  -sFILESYSTEM=0 --js-library ${T3DV_SOURCE_ROOT}/web/src/t3dv_hooks.lib.js)
set_property(TARGET t3dv_core APPEND PROPERTY LINK_DEPENDS
             ${T3DV_SOURCE_ROOT}/web/src/t3dv_hooks.lib.js)
set_target_properties(t3dv_core PROPERTIES SUFFIX ".js" RUNTIME_OUTPUT_DIRECTORY ${T3DV_WEB_OUT})
