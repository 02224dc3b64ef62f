t3dv_add_test(test_quality SOURCES test_quality.cpp test_quality_nearest.cpp
              MODULES core mesh quality)
