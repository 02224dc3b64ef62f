# The decode half of the codec (what the decoder library carries): keyframe bitstreams, the
# codec's chunk and record layouts, node transforms, skinning, residuals, the Decoder, the
# stored dictionary's readers and the codec hooks (Draco and zstd). Their writers are
# codec_write (t3dv::codec only); the encoder lives in src/encoder.
t3dv_module(codec
  SOURCES keyframe_codec.cpp rigid_transform.cpp skinning.cpp payloads.cpp residual.cpp
          decoder.cpp residual_chain.cpp stored_dictionary.cpp subdivision.cpp codec_hooks.cpp
          codec_hooks_library.cpp derived_keyframe.cpp
  DEPS t3dv_core t3dv_mesh t3dv_container t3dv_dictionary draco::draco zstd::libzstd_shared)
t3dv_module(codec_write EXTENDS codec
  SOURCES keyframe_encode.cpp payloads_write.cpp stored_dictionary_write.cpp
  DEPS t3dv_codec draco::draco zstd::libzstd_shared)
