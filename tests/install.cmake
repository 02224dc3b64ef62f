# The installed package works for a consumer project (CMake config and pkg-config). Sanitizer
# builds are skipped: their static libraries need the sanitizer runtime in the consumer too.
if(NOT T3DV_SANITIZE)
  add_test(NAME install.consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.consumer PROPERTIES LABELS "install" TIMEOUT 300)
endif()
