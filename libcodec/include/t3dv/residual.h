// The residual layer's normative arithmetic (spec/reconstruction.md §4): a keyframe vertex is
// displaced along the normal of the skinned surface by its decoded residual. Normals are
// accumulated over *weld classes* (vertices with bit-identical rest positions, i.e. the copies
// Draco makes at UV seams) so that the copies of one surface point move together and seams do
// not open. Everything is float32 in the order stated, so decoders agree bit for bit.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "t3dv/mesh.h"

namespace t3dv {

/// weld[v] = the smallest vertex index u whose rest position has the same three float32 bit
/// patterns as v's (so weld[weld[v]] == weld[v] and weld[v] <= v).
std::vector<std::uint32_t> weld_classes(std::span<const Vec3f> rest);

/// Unit normals of a deformed keyframe: for each triangle (a, b, c) in order, with
/// e1 = p_b − p_a and e2 = p_c − p_a (per component), n = cross(e1, e2) =
/// (e1y·e2z − e1z·e2y, e1z·e2x − e1x·e2z, e1x·e2y − e1y·e2x) is added to the accumulator of
/// weld[a], then weld[b], then weld[c]; then every accumulator N with l = (Nx·Nx + Ny·Ny) + Nz·Nz
/// > 0 becomes N / sqrt(l) (three divisions), others (0, 0, 0); normal[v] = that of weld[v].
/// Preconditions: triangle indices < positions.size() == weld.size() == out.size().
void weld_normals(std::span<const Vec3f> positions, std::span<const Triangle> triangles,
                  std::span<const std::uint32_t> weld, std::span<Vec3f> out);

/// What weld_normals needs from a keyframe's connectivity, computed once per keyframe.
struct WeldTopology {
  std::vector<Triangle> targets;     ///< per triangle, the weld roots of its corners
  std::vector<std::uint32_t> roots;  ///< v with weld[v] == v, increasing
  std::vector<std::pair<std::uint32_t, std::uint32_t>> copies;  ///< (v, weld[v]), weld[v] != v
};

/// Precondition: triangle indices < weld.size(); weld as weld_classes returns it.
WeldTopology weld_topology(std::span<const Triangle> triangles,
                           std::span<const std::uint32_t> weld);

/// The same normals as weld_normals(positions, triangles, weld, out), bit for bit, from the
/// precomputed topology of (triangles, weld).
/// Preconditions: as weld_normals; `topology` was computed from these triangles.
void weld_normals(std::span<const Vec3f> positions, std::span<const Triangle> triangles,
                  const WeldTopology& topology, std::span<Vec3f> out);

/// p_v += d_v · n_v per component, with d_v = float(values[v]) · step (float32).
/// Preconditions: equal sizes.
void apply_residual(std::span<Vec3f> positions, std::span<const Vec3f> normals,
                    std::span<const std::int32_t> values, float step);

}  // namespace t3dv
