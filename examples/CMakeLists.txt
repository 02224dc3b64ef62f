# Programs that embed the decoder through its C interface (t3dv/t3dv.h), built and installed
# with the library: t3dv_c_decode (examples/decode_frame.c, plain C99).
add_executable(t3dv_c_decode decode_frame.c)
set_target_properties(t3dv_c_decode PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                               C_EXTENSIONS OFF)
target_link_libraries(t3dv_c_decode PRIVATE t3dv::decoder)
install(TARGETS t3dv_c_decode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(BUILD_SHARED_LIBS)
  # Installed next to the shared decoder library: found relative to the executable.
  set_target_properties(t3dv_c_decode PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
