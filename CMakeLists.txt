cmake_minimum_required(VERSION 3.25)
project(t3dv VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "Content-based compression of 3D video (textured mesh sequences)")

# The newest .t3dv format version the decoder implements (spec/t3dv-format-2.md; it reads every
# major from 1 to this one; format.h must agree, a static_assert checks) and the shared decoder
# library's ABI version (its SOVERSION).
set(T3DV_FORMAT_VERSION_MAJOR 2)
set(T3DV_FORMAT_VERSION_MINOR 0)
set(T3DV_ABI_VERSION 0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(T3DV_BUILD_ENCODER
       "Build everything (encoder, analysis, tools, tests, benchmarks); OFF builds the decoder \
library, its C interface and examples/ alone, needing only Draco, zstd, xxHash and Eigen" ON)
option(T3DV_SIMD "Compile the decoder's SSE2 paths where the CPU has them (OFF: scalar only, \
bit-identical)" ON)
option(T3DV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(T3DV_BUILD_TESTS "Build the test suite" ON)
option(T3DV_BUILD_BENCH "Build the benchmarks" ON)
option(T3DV_FUZZ "Build the libFuzzer targets in fuzz/ (clang++ only; checksums are not checked)" OFF)
# The web parts (web/: the decoder in WebAssembly, the player page) need emscripten, node and npm
# (tools/setup.sh) and are skipped when those are missing. Off by default in sanitizer builds
# (emscripten is another toolchain) and in decoder-only builds (the install tests' own builds).
if(T3DV_SANITIZE OR NOT T3DV_BUILD_ENCODER)
  set(T3DV_BUILD_WEB_DEFAULT OFF)
else()
  set(T3DV_BUILD_WEB_DEFAULT ON)
endif()
option(T3DV_BUILD_WEB "Build the web decoder and player into build/<preset>/web (emscripten)"
       ${T3DV_BUILD_WEB_DEFAULT})

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(BUILD_SHARED_LIBS)
  # The shared decoder library exports its C interface only (t3dv/t3dv.h, T3DV_API): the rest is
  # compiled hidden, and a version script (libcodec/t3dv_decoder.map) keeps the C++ runtime's
  # inline instantiations local too. t3dv::codec stays a static library.
  set(CMAKE_CXX_VISIBILITY_PRESET hidden)
  set(CMAKE_C_VISIBILITY_PRESET hidden)
  set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
endif()

# Decoding is specified bit-exactly in float32; FMA contraction would change rounding.
add_compile_options(-ffp-contract=off -Wall -Wextra -Wpedantic -Wshadow)
if(NOT T3DV_SIMD)
  add_compile_definitions(T3DV_NO_SIMD)
endif()
if(T3DV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(draco REQUIRED CONFIG)
find_package(zstd REQUIRED CONFIG)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
if(T3DV_BUILD_ENCODER)
  find_package(OpenImageIO REQUIRED CONFIG)
  include(cmake/t3dvFixImportedIncludes.cmake)
  find_package(TBB REQUIRED CONFIG)
  find_package(tinyobjloader REQUIRED CONFIG)
  find_package(meshoptimizer REQUIRED CONFIG)
  find_package(nanoflann REQUIRED CONFIG)
  find_package(embree 3 REQUIRED CONFIG)
  find_package(nlohmann_json REQUIRED CONFIG)
  find_package(CLI11 REQUIRED CONFIG)
else()
  # The tools, tests and benchmarks use the encoder.
  set(T3DV_BUILD_TESTS OFF)
  set(T3DV_BUILD_BENCH OFF)
endif()

if(T3DV_FUZZ)
  include(fuzz/flags.cmake)
endif()
add_subdirectory(libcodec)
add_subdirectory(examples)
include(cmake/t3dvWeb.cmake)
if(T3DV_BUILD_ENCODER)
  add_subdirectory(tools)
endif()
if(T3DV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(T3DV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(T3DV_FUZZ)
  add_subdirectory(fuzz)
endif()
