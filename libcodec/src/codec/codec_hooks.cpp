// The installed codec hooks (t3dv/codec_hooks.h): one registry for every build, over the
// defaults of the build's default_codec_hooks() (codec_hooks_library.cpp, or the WebAssembly
// decoder's JavaScript-backed ones in web/src/t3dv_web.cpp).
#include "t3dv/codec_hooks.h"

namespace t3dv {
namespace {

CodecHooks& installed() {
  static CodecHooks hooks = default_codec_hooks();
  return hooks;
}

}  // namespace

const CodecHooks& codec_hooks() {
  return installed();
}

void set_codec_hooks(const CodecHooks& hooks) {
  const CodecHooks d = default_codec_hooks();
  CodecHooks& h = installed();
  h.draco_decode = hooks.draco_decode ? hooks.draco_decode : d.draco_decode;
  h.zstd_frame_info = hooks.zstd_frame_info ? hooks.zstd_frame_info : d.zstd_frame_info;
  h.zstd_decompress = hooks.zstd_decompress ? hooks.zstd_decompress : d.zstd_decompress;
}

}  // namespace t3dv
