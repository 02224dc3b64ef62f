# A C-only project that consumes an installed decoder-only t3dv by its CMake package, as a
# player's native plug-in would (tests/consumer/run_decoder.sh).
cmake_minimum_required(VERSION 3.25)
project(t3dv_c_consumer LANGUAGES C)
find_package(t3dv 0.1 REQUIRED CONFIG COMPONENTS decoder)
add_executable(decode_digest decode_digest.c)
set_target_properties(decode_digest PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                               C_EXTENSIONS OFF)
target_compile_options(decode_digest PRIVATE -pedantic -Wall -Wextra -Werror)
target_link_libraries(decode_digest PRIVATE t3dv::decoder)
