// Keyframe simplification: fewer keyframe vertices within an error the keyframe already accepts.
#pragma once

#include "t3dv/mesh.h"

namespace t3dv::encoder_detail {

/// `mesh` (one submesh, as extract_submesh makes it) simplified by edge collapses while the
/// surface stays within `max_error` metres of the original (meshoptimizer's quadric error).
/// UV seams and open borders are kept in place, so textures stay mapped and submeshes that
/// share a border stay joined. Returns the mesh unchanged when max_error <= 0 or nothing can be
/// collapsed. Vertices and UVs are renumbered in order of first use.
Mesh simplify_keyframe_mesh(const Mesh& mesh, double max_error);

}  // namespace t3dv::encoder_detail
