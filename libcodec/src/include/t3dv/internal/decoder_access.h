// Internal (not installed): what the library, its tools and tests reach inside a Decoder and a
// DecodedFrame. Applications use the public members of t3dv/decoder.h, and for the stored
// dictionary and skims read_stored_dictionary / read_stored_skims (t3dv/stored_dictionary.h).
#pragma once

#include "t3dv/container.h"
#include "t3dv/decoder.h"

namespace t3dv::internal {

struct DecoderAccess {
  /// The decoder's validating container reader (valid while the decoder lives).
  static const ContainerReader& container(const Decoder& d) { return d.container(); }
  /// The identity of the keyframe connectivity a frame holds (the decoder's reuse check).
  static const void*& topology_owner(DecodedFrame& f) { return f.topology_owner_; }
  static const void* topology_owner(const DecodedFrame& f) { return f.topology_owner_; }
};

/// The container a decoder reads (ContainerReader: chunks, frames, arrival of a push stream).
inline const ContainerReader& decoder_container(const Decoder& d) {
  return DecoderAccess::container(d);
}

}  // namespace t3dv::internal
