# The dict / skim chunks of a .t3dv (t3dv/stored_dictionary.h), in files built by ContainerWriter.
t3dv_add_test(test_stored_dictionary SOURCES test_stored_dictionary.cpp
              MODULES core mesh container dictionary codec LIBS PkgConfig::XXHASH)
