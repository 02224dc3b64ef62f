t3dv_add_test(test_dictionary
  SOURCES test_dictionary.cpp test_dictionary_skim.cpp test_dictionary_recognition.cpp
          test_dictionary_io.cpp
  MODULES core mesh dictionary)
# t3dv describe (needs the tool and the analysis module's .t3da writer).
t3dv_add_test(test_dictionary_cli SOURCES test_dictionary_cli.cpp
  MODULES core mesh io topology analysis LIBS nlohmann_json::nlohmann_json)
# Recognition with the real SIM on small synth captures (self-recognition, label transfer).
if(TARGET t3dv_synth AND TARGET t3dv_topology)
  t3dv_add_test(test_recognition_synth SOURCES test_recognition_synth.cpp
    MODULES core mesh io synth topology dictionary LIBS TBB::tbb)
endif()
# Learned label switches of recognition on hand-built timelines.
t3dv_add_test(test_recognition_switches SOURCES test_recognition_switches.cpp
  MODULES core mesh dictionary)
