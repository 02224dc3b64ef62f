# Each module's tests are declared in tests/<module>.cmake with t3dv_add_test().
find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# t3dv_add_test(NAME SOURCES ... MODULES core mesh ... [LIBS ...] [LABELS slow])
# Every GoogleTest case becomes its own ctest test (so ctest prints each one's time).
# Tests find committed data under T3DV_TEST_DATA_DIR and the built tool at T3DV_TOOL.
function(t3dv_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;MODULES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  t3dv_link_modules(${name} ${T_MODULES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gmock GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    T3DV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    T3DV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    T3DV_TOOL="$<TARGET_FILE:t3dv>")
  set(labels unit)
  if(T_LABELS)
    set(labels ${T_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 120
                       DISCOVERY_MODE PRE_TEST)
endfunction()

file(GLOB T3DV_TEST_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT T3DV_TEST_FRAGMENTS)
foreach(f ${T3DV_TEST_FRAGMENTS})
  include(${f})
endforeach()
