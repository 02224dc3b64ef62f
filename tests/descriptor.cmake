# Leader descriptors (t3dv/internal/reeb_descriptor.h): exact SIM round trip on synth frames, mutations.
if(TARGET t3dv_synth)
  t3dv_add_test(test_reeb_descriptor SOURCES test_reeb_descriptor.cpp
                MODULES core mesh io synth topology)
endif()
