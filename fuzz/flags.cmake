# Included by the top-level CMakeLists.txt before the library when T3DV_FUZZ=ON: the whole build
# is instrumented for libFuzzer + ASan/UBSan and compiled with
# FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION, which makes the container accept every checksum so
# that mutated inputs reach the parsers. Such a build must never be used for anything but fuzzing.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "T3DV_FUZZ=ON needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()
add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
