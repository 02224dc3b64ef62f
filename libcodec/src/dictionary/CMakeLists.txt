# module dictionary: what the decoder needs of the dictionary (spec/dictionary.md): its payload
# parser with the Markov graph and cycle occurrences it rebuilds and checks. Depends only on
# core (shapes come through the ShapeOracle interface, not the topology module).
t3dv_module(dictionary
  SOURCES serialize.cpp markov.cpp cycles.cpp
  DEPS t3dv_core)
# dictionary_learn: learning (classes, isolated patterns), annotations, queries, skims,
# recognition and the payload writer (t3dv::codec only).
t3dv_module(dictionary_learn EXTENDS dictionary
  SOURCES clustering.cpp isolated.cpp learn.cpp annotations.cpp queries.cpp skim.cpp
          recognition.cpp serialize_write.cpp
  DEPS t3dv_dictionary)
