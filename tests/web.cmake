# The web parts (web/, cmake/t3dvWeb.cmake), release builds with emscripten, node and npm only.
# web.conformance: the WebAssembly decoder's Node adapter (build/<preset>/web/decode.mjs) as a
# decoder command of the conformance runner, over every frame of every vector (bit-exactness
# with draco3d's and fzstd's decoders behind the codec hooks).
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
