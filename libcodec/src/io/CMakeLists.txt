t3dv_module(io
  SOURCES file_util.cpp mesh_io.cpp obj_reader.cpp obj_writer.cpp ply_reader.cpp ply_writer.cpp
          image_io.cpp capture.cpp labels.cpp staged_directory.cpp
  DEPS t3dv_core t3dv_mesh OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
