# libcodec is built from one OBJECT library per module (src/<module>/), so that a module and its
# tests build on their own. Two installable libraries are assembled from them:
#   t3dv::decoder  what a player needs: the decoder, its C interface (t3dv/t3dv.h), the stored
#                  dictionary's readers. No OpenImageIO, no encoder, recognizer or writer code.
#                  Static, or shared with -DBUILD_SHARED_LIBS=ON (exports t3dv_* only).
#   t3dv::codec    everything (decoder + analysis, encoder, I/O, synth, metric); static.
set(T3DV_PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The internal headers shared between modules and with tools/, tests/, bench/ and fuzz/
# (t3dv/internal/*.h): in the build tree's include path, never installed.
set(T3DV_INTERNAL_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/src/include)
# Generated public headers: t3dv/version.h (the SDK and format versions, from the project's).
set(T3DV_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/generated/include)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${T3DV_GENERATED_INCLUDE}/t3dv/version.h
               @ONLY)

# Module object libraries are t3dv_<module>; the aggregates are t3dv_lib_<name> (exported as
# t3dv::decoder / t3dv::codec).
# t3dv_module(NAME SOURCES ... [DEPS ...] [EXTENDS BASE]): DEPS are other t3dv_<module> names or
# external targets; they give include paths and usage requirements (objects are linked by the
# aggregate libraries and by t3dv_link_modules()). EXTENDS names the decode-side module whose
# write side this is (container_write extends container, ...): it is built only with
# T3DV_BUILD_ENCODER, goes into t3dv::codec but not t3dv::decoder, and t3dv_link_modules(BASE)
# links it too.
function(t3dv_module name)
  cmake_parse_arguments(M "" "EXTENDS" "SOURCES;DEPS" ${ARGN})
  if(M_EXTENDS AND NOT T3DV_BUILD_ENCODER)
    return()
  endif()
  add_library(t3dv_${name} OBJECT ${M_SOURCES})
  target_include_directories(t3dv_${name} PUBLIC $<BUILD_INTERFACE:${T3DV_PUBLIC_INCLUDE}>
                                          $<BUILD_INTERFACE:${T3DV_INTERNAL_INCLUDE}>
                                          $<BUILD_INTERFACE:${T3DV_GENERATED_INCLUDE}>
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(t3dv_${name} PUBLIC ${M_DEPS})
  set_property(GLOBAL APPEND PROPERTY T3DV_MODULES ${name})
  if(M_EXTENDS)
    set_property(GLOBAL APPEND PROPERTY T3DV_MODULE_EXTENSIONS_${M_EXTENDS} ${name})
  endif()
endfunction()

# t3dv_link_modules(TARGET mod...): link the objects of the listed modules (and of their write
# sides) into TARGET (tests link only the modules they exercise).
# Linking an OBJECT library directly links its objects; transitive ones are not, so list every
# module needed (dependencies included).
function(t3dv_link_modules target)
  foreach(m ${ARGN})
    target_link_libraries(${target} PRIVATE t3dv_${m})
    get_property(extensions GLOBAL PROPERTY T3DV_MODULE_EXTENSIONS_${m})
    foreach(e ${extensions})
      target_link_libraries(${target} PRIVATE t3dv_${e})
    endforeach()
  endforeach()
endfunction()

# Modules in dependency order; each src/<m>/CMakeLists.txt calls t3dv_module(<m> ...). The
# decoder's modules come first; the others exist only with T3DV_BUILD_ENCODER.
set(T3DV_DECODER_MODULES core mesh container dictionary codec capi)
set(T3DV_MODULE_DIRS ${T3DV_DECODER_MODULES})
if(T3DV_BUILD_ENCODER)
  list(APPEND T3DV_MODULE_DIRS io synth quality topology analysis fitting encoder transcode)
endif()
foreach(m ${T3DV_MODULE_DIRS})
  add_subdirectory(src/${m})
endforeach()
get_property(T3DV_CODEC_MODULES GLOBAL PROPERTY T3DV_MODULES)
set(T3DV_DECODER_MODULES ${T3DV_DECODER_MODULES} PARENT_SCOPE)
set(T3DV_CODEC_MODULES ${T3DV_CODEC_MODULES} PARENT_SCOPE)

# t3dv_aggregate(TARGET STATIC|SHARED|DEFAULT modules...): a library of the modules' objects.
function(t3dv_aggregate target kind)
  if(kind STREQUAL "DEFAULT")
    add_library(${target})
  else()
    add_library(${target} ${kind})
  endif()
  foreach(m ${ARGN})
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:t3dv_${m}>)
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${T3DV_PUBLIC_INCLUDE}>
                                              $<BUILD_INTERFACE:${T3DV_INTERNAL_INCLUDE}>
                                              $<BUILD_INTERFACE:${T3DV_GENERATED_INCLUDE}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
endfunction()

t3dv_aggregate(t3dv_lib_decoder DEFAULT ${T3DV_DECODER_MODULES})
target_link_libraries(t3dv_lib_decoder PUBLIC Eigen3::Eigen PRIVATE draco::draco zstd::libzstd_shared
                                   PkgConfig::XXHASH)
set_target_properties(t3dv_lib_decoder PROPERTIES EXPORT_NAME decoder OUTPUT_NAME t3dv_decoder)
if(BUILD_SHARED_LIBS)
  # libt3dv_decoder.so.<ABI>: the C interface's ABI version (t3dv/version.h, T3DV_ABI_VERSION).
  set_target_properties(t3dv_lib_decoder PROPERTIES VERSION ${PROJECT_VERSION}
                                                    SOVERSION ${T3DV_ABI_VERSION})
  target_compile_definitions(t3dv_lib_decoder INTERFACE T3DV_SHARED)
  if(NOT APPLE AND NOT WIN32)  # GNU ld / lld version scripts (elsewhere: visibility alone)
    target_link_options(t3dv_lib_decoder PRIVATE
                        -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/t3dv_decoder.map)
    set_property(TARGET t3dv_lib_decoder APPEND PROPERTY LINK_DEPENDS
                 ${CMAKE_CURRENT_SOURCE_DIR}/t3dv_decoder.map)
  endif()
endif()
add_library(t3dv::decoder ALIAS t3dv_lib_decoder)

if(T3DV_BUILD_ENCODER)
  t3dv_aggregate(t3dv_lib_codec STATIC ${T3DV_CODEC_MODULES})
  target_link_libraries(t3dv_lib_codec PUBLIC Eigen3::Eigen PRIVATE
    OpenImageIO::OpenImageIO TBB::tbb tinyobjloader::tinyobjloader meshoptimizer::meshoptimizer
    nanoflann::nanoflann embree draco::draco zstd::libzstd_shared PkgConfig::XXHASH)
  set_target_properties(t3dv_lib_codec PROPERTIES EXPORT_NAME codec OUTPUT_NAME t3dv_codec)
  add_library(t3dv::codec ALIAS t3dv_lib_codec)
endif()

# --- installation: headers, libraries, CMake package, pkg-config -------------------------------
# Only the stable API is installed (docs/architecture.md "Public API and internals"): the
# decoder's headers (the C interface, and the C++ decoder with what it includes), and with the
# encoder the studio API (encoder, mesh I/O, metric, skim transcoding). The headers under
# src/include/t3dv/internal/ are the library's own, shared with tools/, tests/, bench/ and
# fuzz/ in this repository: never installed. tests/consumer/run.sh checks that each installed
# header compiles on its own against the installed prefix.
set(T3DV_DECODER_HEADERS t3dv.h codec_hooks.h container.h decoder.h dictionary.h dictionary_io.h
    format.h index.h mesh.h skim.h status.h stored_dictionary.h)
set(T3DV_CODEC_HEADERS encoder.h io.h quality.h skim_transcode.h)
set(T3DV_INSTALLED_HEADERS ${T3DV_DECODER_HEADERS})
if(T3DV_BUILD_ENCODER)
  list(APPEND T3DV_INSTALLED_HEADERS ${T3DV_CODEC_HEADERS})
endif()
list(TRANSFORM T3DV_INSTALLED_HEADERS PREPEND include/t3dv/)
install(FILES ${T3DV_INSTALLED_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/t3dv)
install(FILES ${T3DV_GENERATED_INCLUDE}/t3dv/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/t3dv)
include(CMakePackageConfigHelpers)
# One export set per component, so that find_package(t3dv COMPONENTS decoder) loads (and finds
# the dependencies of) the decoder alone.
install(TARGETS t3dv_lib_decoder EXPORT t3dvDecoderTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT t3dvDecoderTargets NAMESPACE t3dv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/t3dv)
set(T3DV_COMPONENTS decoder)
if(T3DV_BUILD_ENCODER)
  install(TARGETS t3dv_lib_codec EXPORT t3dvCodecTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT t3dvCodecTargets NAMESPACE t3dv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/t3dv)
  list(APPEND T3DV_COMPONENTS codec)
endif()
if(BUILD_SHARED_LIBS)
  set(T3DV_DECODER_SHARED ON)
else()
  set(T3DV_DECODER_SHARED OFF)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/t3dvConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/t3dvConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/t3dv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/t3dvConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/t3dvConfig.cmake
              ${PROJECT_SOURCE_DIR}/cmake/t3dvFixImportedIncludes.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/t3dvConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/t3dv)
# pkg-config files locate the prefix relative to themselves: one '..' per libdir component + 1.
string(REGEX REPLACE "[^/]+" ".." T3DV_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
# A static decoder's dependencies are public (`pkg-config --libs` must link them); a shared
# one's are private (its users link libt3dv_decoder.so alone).
if(BUILD_SHARED_LIBS)
  set(T3DV_PC_DECODER_REQUIRES "Requires.private: draco libzstd libxxhash")
  set(T3DV_PC_DECODER_CFLAGS "-DT3DV_SHARED")
  set(T3DV_PC_DECODER_LIBS "")
else()
  set(T3DV_PC_DECODER_REQUIRES "Requires: eigen3 draco libzstd libxxhash")
  set(T3DV_PC_DECODER_CFLAGS "")
  # The library is C++: a C program linking it statically needs the C++ runtime.
  set(T3DV_PC_DECODER_LIBS "-lstdc++ -lm")
endif()
foreach(pc ${T3DV_COMPONENTS})
  configure_file(${PROJECT_SOURCE_DIR}/cmake/t3dv-${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/t3dv-${pc}.pc
                 @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/t3dv-${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
