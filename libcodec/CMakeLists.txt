# libcodec is built from one OBJECT library per module (src/<module>/), so that a module and its
# tests build on their own. Two installable static libraries are assembled from them:
#   t3dv::decoder  what a player needs (no OpenImageIO, no encoder)
#   t3dv::codec    everything (decoder + analysis, encoder, I/O, synth, metric)
set(T3DV_PUBLIC_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Generated public headers: t3dv/version.h (the SDK and format versions, from the project's).
set(T3DV_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/generated/include)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${T3DV_GENERATED_INCLUDE}/t3dv/version.h
               @ONLY)

# Module object libraries are t3dv_<module>; the aggregates are t3dv_lib_<name> (exported as
# t3dv::decoder / t3dv::codec).
# t3dv_module(NAME SOURCES ... [DEPS ...]): DEPS are other t3dv_<module> names or external
# targets; they give include paths and usage requirements (objects are linked by the aggregate
# libraries and by t3dv_link_modules()).
function(t3dv_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(t3dv_${name} OBJECT ${M_SOURCES})
  target_include_directories(t3dv_${name} PUBLIC $<BUILD_INTERFACE:${T3DV_PUBLIC_INCLUDE}>
                                          $<BUILD_INTERFACE:${T3DV_GENERATED_INCLUDE}>
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(t3dv_${name} PUBLIC ${M_DEPS})
  set_property(GLOBAL APPEND PROPERTY T3DV_MODULES ${name})
endfunction()

# t3dv_link_modules(TARGET mod...): link the objects of the listed modules into TARGET
# (tests link only the modules they exercise).
# Linking an OBJECT library directly links its objects; transitive ones are not, so list every
# module needed (dependencies included).
function(t3dv_link_modules target)
  foreach(m ${ARGN})
    target_link_libraries(${target} PRIVATE t3dv_${m})
  endforeach()
endfunction()

# Modules in dependency order; each src/<m>/CMakeLists.txt calls t3dv_module(<m> ...).
foreach(m core mesh container codec capi io synth quality topology dictionary fitting encoder)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()
get_property(T3DV_CODEC_MODULES GLOBAL PROPERTY T3DV_MODULES)
set(T3DV_DECODER_MODULES core mesh)
foreach(m container dictionary codec capi)
  if(TARGET t3dv_${m})
    list(APPEND T3DV_DECODER_MODULES ${m})
  endif()
endforeach()
set(T3DV_DECODER_MODULES ${T3DV_DECODER_MODULES} PARENT_SCOPE)
set(T3DV_CODEC_MODULES ${T3DV_CODEC_MODULES} PARENT_SCOPE)

function(t3dv_aggregate target)
  add_library(${target} STATIC)
  foreach(m ${ARGN})
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:t3dv_${m}>)
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${T3DV_PUBLIC_INCLUDE}>
                                              $<BUILD_INTERFACE:${T3DV_GENERATED_INCLUDE}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
endfunction()

t3dv_aggregate(t3dv_lib_decoder ${T3DV_DECODER_MODULES})
target_link_libraries(t3dv_lib_decoder PUBLIC Eigen3::Eigen PRIVATE draco::draco zstd::libzstd_shared
                                   PkgConfig::XXHASH)
set_target_properties(t3dv_lib_decoder PROPERTIES EXPORT_NAME decoder OUTPUT_NAME t3dv_decoder)

t3dv_aggregate(t3dv_lib_codec ${T3DV_CODEC_MODULES})
target_link_libraries(t3dv_lib_codec PUBLIC Eigen3::Eigen PRIVATE
  OpenImageIO::OpenImageIO TBB::tbb tinyobjloader::tinyobjloader meshoptimizer::meshoptimizer
  nanoflann::nanoflann embree draco::draco zstd::libzstd_shared PkgConfig::XXHASH)
set_target_properties(t3dv_lib_codec PROPERTIES EXPORT_NAME codec OUTPUT_NAME t3dv_codec)

add_library(t3dv::decoder ALIAS t3dv_lib_decoder)
add_library(t3dv::codec ALIAS t3dv_lib_codec)

# --- installation: headers, libraries, CMake package, pkg-config -------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/t3dv DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${T3DV_GENERATED_INCLUDE}/t3dv/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/t3dv)
install(TARGETS t3dv_lib_decoder t3dv_lib_codec EXPORT t3dvTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT t3dvTargets NAMESPACE t3dv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/t3dv)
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
foreach(pc t3dv-codec t3dv-decoder)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
