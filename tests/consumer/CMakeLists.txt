# A tiny project that consumes an installed t3dv, as a player or studio tool would.
cmake_minimum_required(VERSION 3.25)
project(t3dv_consumer LANGUAGES CXX)
find_package(t3dv REQUIRED CONFIG)
add_executable(uses_decoder uses_decoder.cpp)
target_link_libraries(uses_decoder PRIVATE t3dv::decoder)
add_executable(uses_codec uses_codec.cpp)
target_link_libraries(uses_codec PRIVATE t3dv::codec)
