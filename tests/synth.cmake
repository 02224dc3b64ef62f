# The built-in sample capture: generator properties, script parsing, writer determinism, CLI.
t3dv_add_test(test_synth SOURCES test_synth.cpp test_synth_script.cpp test_synth_write.cpp
              test_synth_motion.cpp
              MODULES core mesh io synth
              LIBS OpenImageIO::OpenImageIO TBB::tbb nlohmann_json::nlohmann_json)
add_dependencies(test_synth t3dv)
# Every 5th frame of the default capture at the default size: closed manifold, topology seen.
t3dv_add_test(test_synth_sweep SOURCES test_synth_sweep.cpp MODULES core mesh io synth
              LIBS OpenImageIO::OpenImageIO TBB::tbb LABELS slow)
