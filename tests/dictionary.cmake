t3dv_add_test(test_dictionary
  SOURCES test_dictionary.cpp test_dictionary_skim.cpp test_dictionary_recognition.cpp
          test_dictionary_io.cpp
  MODULES core mesh dictionary)
