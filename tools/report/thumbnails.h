// Keyframe thumbnails of the report: the most used keyframes of a .t3dv (by the number of
// frames the index maps to them), each decoded through t3dv::Decoder as the first frame that
// uses it, rendered by the software rasteriser (raster.h) with its embedded texture, PNG.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/status.h"

namespace t3dv::report {

struct Thumbnail {
  KeyframeIndex keyframe;
  std::uint32_t frames = 0;  ///< frames of the file that use this keyframe
  FrameIndex first_frame;    ///< the frame decoded and drawn
  std::uint32_t triangles = 0;
  std::uint32_t vertices = 0;
  bool textured = false;
  std::string png_data_uri;
};

/// Per keyframe, the number of frames using it and the first such frame (kNone-valued
/// FrameIndex when unused), from the container index.
struct KeyframeUse {
  KeyframeIndex keyframe;
  std::uint32_t frames = 0;
  FrameIndex first_frame;
};
std::vector<KeyframeUse> keyframe_usage(const ContainerReader& file);

/// Thumbnails of the `max_count` keyframes used by the most frames (ties: lower keyframe
/// first), in that order, `size`×`size` pixels. Decoding runs in parallel with one Decoder per
/// worker thread; `on_done` after each thumbnail. Errors: those of Decoder::open / decode
/// (naming the frame), of texture decoding (naming the texture) and of the rasteriser.
Result<std::vector<Thumbnail>> render_thumbnails(const std::string& path,
                                                 const ContainerReader& file, std::size_t max_count,
                                                 int size = 160,
                                                 const std::function<void()>& on_done = {});

}  // namespace t3dv::report
