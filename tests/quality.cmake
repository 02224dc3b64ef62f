t3dv_add_test(test_quality SOURCES test_quality.cpp test_quality_nearest.cpp
              MODULES core mesh quality)
# End to end through the built tool.
t3dv_add_test(test_quality_cli SOURCES test_quality_cli.cpp MODULES core mesh io
              LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_quality_cli t3dv)
# The voxelizer's SIMD switch (libcodec/src/quality/simd.h), so both paths are tested.
target_include_directories(test_quality PRIVATE ${PROJECT_SOURCE_DIR}/libcodec/src/quality)
