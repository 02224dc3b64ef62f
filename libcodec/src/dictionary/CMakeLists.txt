# module dictionary: classes, Markov graph, cycles, skims, labels, recognition, payload bytes.
# Depends only on core (shapes come through the ShapeOracle interface, not the topology module),
# so the decode-only library can carry the skim tables and labels.
t3dv_module(dictionary
  SOURCES clustering.cpp isolated.cpp markov.cpp cycles.cpp learn.cpp annotations.cpp
          queries.cpp skim.cpp recognition.cpp serialize.cpp
  DEPS t3dv_core t3dv_mesh)
