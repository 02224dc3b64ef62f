// A small software rasteriser for the report's keyframe thumbnails: an orthographic front view
// (looking down −z, y up) fitted to the mesh's bounding box, a z-buffer, flat Lambert shading
// (two-sided, so a mesh with inconsistent winding still renders) and an optional diffuse texture
// per material looked up through the per-corner UVs. Supersampled and box-filtered for smooth
// edges. No OpenGL, no dependency beyond the mesh and image types.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "t3dv/io.h"
#include "t3dv/mesh.h"
#include "t3dv/status.h"

namespace t3dv::report {

struct RasterOptions {
  int width = 160;
  int height = 160;
  int supersample = 2;  ///< samples per pixel along each axis (1..4)
  /// Empty border on each side, as a fraction of the image's smaller side: the bbox's x/y
  /// extent is scaled uniformly to fit inside it and centred.
  float margin = 0.05f;
  /// Direction toward the light (normalised internally); the default is above-front-left.
  std::array<float, 3> light{-0.35f, 0.45f, 0.82f};
  float ambient = 0.25f;
  /// RGBA of pixels no triangle covers (default: transparent).
  std::array<std::uint8_t, 4> background{0, 0, 0, 0};
  /// RGB of triangles without a texture: multiplied by the material's diffuse colour.
  std::array<std::uint8_t, 3> base_color{200, 200, 205};
};

/// What a render covered, for callers and tests.
struct RasterStats {
  std::size_t covered_pixels = 0;  ///< output pixels at least one triangle sample covers
  std::size_t triangles_drawn = 0;
};

/// Renders `mesh` into an RGBA image of options.width × options.height. `material_textures[m]`
/// is the diffuse texture of material m (nullptr or missing: untextured); it is sampled
/// (bilinear, wrapping) through mesh.uvs / mesh.uv_triangles, with UV (0,0) at the image's
/// bottom-left. Textures must have 1..4 channels.
/// Errors: kInvalidArgument (size outside 1..4096, supersample outside 1..4, a mesh whose
/// triangles index out of range, a texture whose pixel count is not width·height·channels).
/// An empty mesh or one with a degenerate bbox gives the background only (not an error).
Result<Image> render_front_view(const Mesh& mesh,
                                const std::vector<const Image*>& material_textures,
                                const RasterOptions& options = {}, RasterStats* stats = nullptr);

}  // namespace t3dv::report
