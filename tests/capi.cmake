# The C interface (t3dv/t3dv.h): against the C++ decoder on the conformance vectors.
t3dv_add_test(test_capi
  SOURCES test_capi.cpp
  MODULES core mesh container dictionary codec capi)
# The public C header compiles as strict C99 (no C++, no extensions, no warnings).
add_library(t3dv_c99_header_check OBJECT capi_c99_check.c)
target_include_directories(t3dv_c99_header_check PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/include
                                                         ${PROJECT_BINARY_DIR}/generated/include)
set_target_properties(t3dv_c99_header_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                       C_EXTENSIONS OFF)
target_compile_options(t3dv_c99_header_check PRIVATE -pedantic-errors -Wall -Wextra -Werror)
add_dependencies(test_capi t3dv_c99_header_check)
