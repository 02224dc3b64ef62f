# bench_compare: t3dv over its quality range against per-frame Draco (qp 7..14, cl 7, qt 10)
# on the same frames, one table + BD-rate + SVG RD plot. bench_decode: decode speed against
# Draco (non-keyframe frame, playback, cold seek). bench_play: the playback child process both
# run to measure a player's memory (linked with t3dv::decoder only, as a player is).
if(TARGET t3dv_encoder AND TARGET t3dv_codec)
  set(_cmp ${CMAKE_CURRENT_SOURCE_DIR})
  add_executable(bench_play ${_cmp}/bench_play.cpp ${_cmp}/compare_playback.cpp
                            ${_cmp}/compare_draco.cpp)
  target_link_libraries(bench_play PRIVATE t3dv::decoder draco::draco nlohmann_json::nlohmann_json)
  foreach(b bench_compare bench_decode)
    add_executable(${b} ${_cmp}/${b}.cpp ${_cmp}/compare_bd_rate.cpp ${_cmp}/compare_svg.cpp
                        ${_cmp}/compare_draco.cpp ${_cmp}/compare_util.cpp
                        ${_cmp}/compare_playback.cpp ${_cmp}/compare_motion.cpp)
    target_link_libraries(${b} PRIVATE t3dv::codec draco::draco nlohmann_json::nlohmann_json
                                       CLI11::CLI11)
    add_dependencies(${b} bench_play)
  endforeach()
endif()
