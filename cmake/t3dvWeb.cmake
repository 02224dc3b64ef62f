# The web parts (web/, issue 22): the decoder in WebAssembly, its ES module, the Node adapter
# and the player page, all written to build/<preset>/web/.
#
# emscripten is a toolchain of its own, so the WASM build is a separate CMake project
# (web/wasm/) configured with emscripten's toolchain file as an ExternalProject: the main
# build's compiler is untouched. The npm packages (draco3d, fzstd, three, puppeteer-core) are
# installed from web/package-lock.json with `npm ci` into build/<preset>/web-deps/.
#
# Sets T3DV_WEB_ENABLED (ON when everything was found) and T3DV_WEB_DIR.
set(T3DV_WEB_ENABLED OFF)
set(T3DV_WEB_DIR ${PROJECT_BINARY_DIR}/web)
if(NOT T3DV_BUILD_WEB)
  return()
endif()
find_program(T3DV_EMCC emcc)
find_program(T3DV_NODE node)
find_program(T3DV_NPM npm)
set(T3DV_EMSCRIPTEN_TOOLCHAIN "/usr/share/emscripten/cmake/Modules/Platform/Emscripten.cmake"
    CACHE FILEPATH "emscripten's CMake toolchain file")
if(NOT T3DV_EMCC OR NOT T3DV_NODE OR NOT T3DV_NPM OR NOT EXISTS ${T3DV_EMSCRIPTEN_TOOLCHAIN})
  message(STATUS "t3dv: web parts skipped (emcc, node, npm or emscripten's toolchain file "
                 "not found; tools/setup.sh installs them)")
  return()
endif()
set(T3DV_WEB_ENABLED ON)
message(STATUS "t3dv: web parts into ${T3DV_WEB_DIR} (emcc ${T3DV_EMCC}, node ${T3DV_NODE})")

# The decoder modules' sources, absolute, without the library-backed codec hooks.
set(T3DV_WEB_SOURCES "")
foreach(m ${T3DV_DECODER_MODULES})
  get_target_property(srcs t3dv_${m} SOURCES)
  get_target_property(dir t3dv_${m} SOURCE_DIR)
  foreach(s ${srcs})
    if(NOT IS_ABSOLUTE ${s})
      set(s ${dir}/${s})
    endif()
    if(NOT s MATCHES "/codec_hooks_library\\.cpp$")
      list(APPEND T3DV_WEB_SOURCES ${s})
    endif()
  endforeach()
endforeach()
list(JOIN T3DV_WEB_SOURCES "|" T3DV_WEB_SOURCES_ARG)

# npm ci from the lockfile (the npm cache makes it work offline once populated).
set(T3DV_WEB_DEPS ${PROJECT_BINARY_DIR}/web-deps)
file(MAKE_DIRECTORY ${T3DV_WEB_DEPS})
set(T3DV_WEB_NPM_STAMP ${T3DV_WEB_DEPS}/node_modules/.package-lock.json)
add_custom_command(
  OUTPUT ${T3DV_WEB_NPM_STAMP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${T3DV_WEB_DEPS}
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/web/package.json
          ${PROJECT_SOURCE_DIR}/web/package-lock.json ${T3DV_WEB_DEPS}
  COMMAND ${T3DV_NPM} ci --prefer-offline --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${T3DV_WEB_NPM_STAMP}
  WORKING_DIRECTORY ${T3DV_WEB_DEPS}
  DEPENDS ${PROJECT_SOURCE_DIR}/web/package.json ${PROJECT_SOURCE_DIR}/web/package-lock.json
  COMMENT "npm ci (web/package-lock.json)"
  VERBATIM)
add_custom_target(t3dv_web_npm ALL DEPENDS ${T3DV_WEB_NPM_STAMP})

include(ExternalProject)
# Under make the sub-build shares the outer build's job slots (-j2 stays -j2).
if(CMAKE_GENERATOR MATCHES "Makefiles")
  set(T3DV_WEB_BUILD_TOOL "$(MAKE)")
else()
  set(T3DV_WEB_BUILD_TOOL ${CMAKE_COMMAND} --build .)
endif()
# Debian's emscripten runs its JS optimiser with node and needs Debian's node modules (acorn)
# on NODE_PATH when the node on PATH is not Debian's own.
set(T3DV_WEB_ENV ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs)
ExternalProject_Add(t3dv_wasm
  SOURCE_DIR ${PROJECT_SOURCE_DIR}/web/wasm
  BINARY_DIR ${PROJECT_BINARY_DIR}/web-wasm
  LIST_SEPARATOR "|"
  CONFIGURE_COMMAND ${T3DV_WEB_ENV} ${CMAKE_COMMAND} -S <SOURCE_DIR> -B <BINARY_DIR>
             -G ${CMAKE_GENERATOR}
             -DCMAKE_TOOLCHAIN_FILE=${T3DV_EMSCRIPTEN_TOOLCHAIN}
             -DCMAKE_BUILD_TYPE=Release
             -DT3DV_WEB_SOURCES=${T3DV_WEB_SOURCES_ARG}
             -DT3DV_SOURCE_ROOT=${PROJECT_SOURCE_DIR}
             -DT3DV_GENERATED_INCLUDE=${PROJECT_BINARY_DIR}/generated/include
             -DT3DV_WEB_OUT=${T3DV_WEB_DIR}
  BUILD_COMMAND ${T3DV_WEB_ENV} ${T3DV_WEB_BUILD_TOOL}
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  USES_TERMINAL_BUILD ON)

# The servable tree: the ES module, the Node adapter, the player page and the npm files it
# loads (copied, never fetched from a CDN). Cheap; runs on every build.
add_custom_target(t3dv_web ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/web -DDEPS=${T3DV_WEB_DEPS}/node_modules
          -DOUT=${T3DV_WEB_DIR} -P ${PROJECT_SOURCE_DIR}/web/assemble.cmake
  COMMENT "web player files into ${T3DV_WEB_DIR}"
  VERBATIM)
add_dependencies(t3dv_web t3dv_wasm t3dv_web_npm)
