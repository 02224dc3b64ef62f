# module container: the .t3dv framing (spec/t3dv-format.md). Part of the decode-only library:
# depends on libxxhash only (no OpenImageIO, no Draco).
t3dv_module(container
  SOURCES checksum.cpp byte_source.cpp reader.cpp writer.cpp chunk_payloads.cpp
  DEPS t3dv_core PkgConfig::XXHASH)
