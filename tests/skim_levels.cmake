# Skim levels 1 and 3 on hand-built class sequences with known answers (spec/dictionary.md §7).
t3dv_add_test(test_skim_levels SOURCES test_skim_levels.cpp MODULES core mesh dictionary)
