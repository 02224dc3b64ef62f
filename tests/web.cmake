# The web parts (web/, cmake/t3dvWeb.cmake), release builds with emscripten, node and npm only.
# web.conformance: the WebAssembly decoder's Node adapter (build/<preset>/web/decode.mjs) as a
# decoder command of the conformance runner, over every frame of every vector (bit-exactness
# with draco3d's and zstddec's decoders behind the codec hooks).
if(T3DV_WEB_ENABLED)
  add_test(NAME web.conformance
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/conformance/run --all --decoder
                   "${T3DV_NODE} ${T3DV_WEB_DIR}/decode.mjs {in} {frame} {out} [--skim {skim}]")
  set_tests_properties(web.conformance PROPERTIES LABELS "web" TIMEOUT 900)
endif()
# web.player: the player page in headless Chromium (web/test/player_test.mjs): a short encode
# plays, the canvas is not blank, frame k's geometry digest equals the C decoder's after
# sequential play and after a seek, errors are shown on the page.
if(T3DV_WEB_ENABLED)
  add_test(NAME web.player
           COMMAND ${T3DV_NODE} ${PROJECT_SOURCE_DIR}/web/test/player_test.mjs
                   --web ${T3DV_WEB_DIR} --deps ${PROJECT_BINARY_DIR}/web-deps
                   --t3dv $<TARGET_FILE:t3dv> --c-decode $<TARGET_FILE:t3dv_c_decode>
                   --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(web.player PROPERTIES LABELS "web" TIMEOUT 300)
endif()
# web.stream: a --faststart file with at least five keyframes served throttled to the page,
# which streams it into the worker's push stream (web/test/stream_test.mjs).
if(T3DV_WEB_ENABLED)
  add_test(NAME web.stream
           COMMAND ${T3DV_NODE} ${PROJECT_SOURCE_DIR}/web/test/stream_test.mjs
                   --web ${T3DV_WEB_DIR} --deps ${PROJECT_BINARY_DIR}/web-deps
                   --t3dv $<TARGET_FILE:t3dv> --c-decode $<TARGET_FILE:t3dv_c_decode>
                   --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(web.stream PROPERTIES LABELS "web" TIMEOUT 300)
endif()
# web.oom: a failed allocation in the WebAssembly decoder (exceptions off: the instance aborts)
# becomes a fatal T3dvError OUT_OF_MEMORY naming the frame and the file (web/test/oom_test.mjs).
if(T3DV_WEB_ENABLED)
  add_test(NAME web.oom
           COMMAND ${T3DV_NODE} ${PROJECT_SOURCE_DIR}/web/test/oom_test.mjs --web ${T3DV_WEB_DIR}
                   --vector ${PROJECT_SOURCE_DIR}/conformance/vectors/single_mesh.t3dv)
  set_tests_properties(web.oom PROPERTIES LABELS "web" TIMEOUT 120)
endif()
# web.lint: the page, its worker, the JS module and the Node scripts through the pinned ESLint
# (eslint.config.js): an undeclared name in the player shows in no other test until its line runs.
if(T3DV_WEB_ENABLED)
  add_test(NAME web.lint
           COMMAND ${T3DV_NODE} ${PROJECT_BINARY_DIR}/web-deps/node_modules/eslint/bin/eslint.js
                   --max-warnings 0 web/player web/t3dv.js web/decode.mjs web/serve.mjs web/test
                   bench/web_bench.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(web.lint PROPERTIES LABELS "web" TIMEOUT 120)
endif()

# web.types: web/t3dv.d.ts type-checks a typed example (web/test/types/example.ts) with the
# pinned TypeScript compiler (tsc --strict --noEmit).
if(T3DV_WEB_ENABLED)
  add_test(NAME web.types
           COMMAND ${T3DV_NODE} ${PROJECT_BINARY_DIR}/web-deps/node_modules/typescript/bin/tsc
                   -p ${PROJECT_SOURCE_DIR}/web/test/types)
  set_tests_properties(web.types PROPERTIES LABELS "web" TIMEOUT 120)
endif()
