# module container: the .t3dv framing (spec/t3dv-format.md). The reader side is part of the
# decode-only library and depends on libxxhash only (no OpenImageIO, no Draco); the writer side
# (container_write: ContainerWriter and the payload encoders) is in t3dv::codec only.
t3dv_module(container
  SOURCES checksum.cpp byte_source.cpp reader.cpp chunk_payloads.cpp
  DEPS t3dv_core PkgConfig::XXHASH)
t3dv_module(container_write EXTENDS container
  SOURCES writer.cpp chunk_payloads_write.cpp
  DEPS t3dv_container)
