# module synth: the built-in sample capture (`t3dv synth`).
t3dv_module(synth SOURCES
  actions.cpp body.cpp mesher.cpp motion_stats.cpp script.cpp synth_capture.cpp texture.cpp
  timeline.cpp
  write_capture.cpp
  DEPS t3dv_core t3dv_mesh t3dv_io Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json)
