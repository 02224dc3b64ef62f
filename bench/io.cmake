# bench_io: OBJ read (ours beside tinyobjloader), OBJ write, PLY binary read/write of a
# 30k-triangle textured mesh, single-threaded.
add_executable(bench_io ${CMAKE_CURRENT_SOURCE_DIR}/bench_io.cpp)
t3dv_link_modules(bench_io core mesh io)
target_link_libraries(bench_io PRIVATE tinyobjloader::tinyobjloader OpenImageIO::OpenImageIO
                                       nlohmann_json::nlohmann_json)
