// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The residual layer's normative level-1 midpoint subdivision (spec/reconstruction.md §4.1):
// every keyframe triangle (a, b, c) becomes four, with one new vertex per edge at the midpoint
// of its weld roots, displaced along the normalised sum of their §4 normals by a quantised
// midpoint residual. The vertex order, UVs, triangle order and weld classes of the output are
// fixed here so that decoders agree bit for bit (float32, no FMA, operations in the stated order).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "t3dv/internal/residual.h"
#include "t3dv/mesh.h"

namespace t3dv {

/// What the subdivision of one keyframe's connectivity needs, computed once per keyframe.
///
/// Numbering (normative): triangles are scanned in order, and within triangle (a, b, c) its
/// edges (a, b), (b, c), (c, a). An edge is the unordered pair of its vertex indices; the first
/// time an edge appears it gets the next new vertex, V + 0, V + 1, ... A *weld edge* is the
/// unordered pair of the two weld roots; the first time a weld edge appears it gets the next
/// midpoint index 0, 1, ... (the order of the midpoint residual values). An edge whose two weld
/// roots are equal (a degenerate edge) still gets a new vertex and a weld edge.
struct SubdivisionTopology {
  std::uint32_t base_vertices = 0;  ///< V, the keyframe's vertex count
  /// Per weld edge (midpoint), its two weld roots, smaller first.
  std::vector<std::array<std::uint32_t, 2>> weld_edges;
  /// Per new vertex j (output vertex V + j): its edge's two vertices, smaller first.
  std::vector<std::array<std::uint32_t, 2>> edges;
  /// Per midpoint, the output index of the first new vertex of its weld edge.
  std::vector<std::uint32_t> midpoint_vertex;
  /// Per new vertex j: the midpoint (weld edge) whose position it takes.
  std::vector<std::uint32_t> midpoint_of;
  /// The 4·T output triangles: triangle i (a, b, c) with new vertices ab, bc, ca of its edges
  /// becomes, at 4i … 4i+3, (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca).
  std::vector<Triangle> triangles;
  /// Weld classes of the output: the keyframe's for v < V; for a new vertex, V + the smallest
  /// new vertex index with the same weld edge. And the topology for weld_normals of the output.
  std::vector<std::uint32_t> weld;
  WeldTopology weld_topology;

  std::uint32_t vertex_count() const { return base_vertices + std::uint32_t(edges.size()); }
  std::uint32_t midpoint_count() const { return std::uint32_t(weld_edges.size()); }
  std::uint64_t bytes() const;  ///< memory held (for cache accounting)
};

/// Builds the topology. Preconditions: triangle indices < weld.size(); weld as weld_classes
/// returns it (weld[v] <= v, weld[weld[v]] == weld[v]).
SubdivisionTopology subdivision_topology(std::span<const Triangle> triangles,
                                         std::span<const std::uint32_t> weld);

/// Output positions (size topology.vertex_count()): out[v] = positions[v] for v < V; for
/// midpoint e with weld roots (a, b): m = (P[a] + P[b]) · 0.5, s = N[a] + N[b],
/// l = (s.x·s.x + s.y·s.y) + s.z·s.z, n = s / sqrt(l) when l > 0 and finite else (0, 0, 0),
/// d = float(values[e]) · step, q = m + d · n (per component); new vertex j takes q of
/// midpoint_of[j]. `normals` are the §4 normals the vertex residual used.
/// Preconditions: positions.size() == normals.size() == V, values.size() == midpoint_count(),
/// out.size() == vertex_count().
void subdivide_positions(const SubdivisionTopology& topology, std::span<const Vec3f> positions,
                         std::span<const Vec3f> normals, std::span<const std::int32_t> values,
                         float step, std::span<Vec3f> out);

/// The midpoints before displacement and their unit directions (what the encoder measures
/// the residual along): m and n of subdivide_positions, per midpoint.
void midpoint_predictions(const SubdivisionTopology& topology, std::span<const Vec3f> positions,
                          std::span<const Vec3f> normals, std::vector<Vec3f>& midpoints,
                          std::vector<Vec3f>& directions);

/// Output UVs: uvs[v] for v < V; new vertex j with edge (a, b): (uv[a] + uv[b]) · 0.5 per
/// component. Precondition: uvs.size() == V.
void subdivide_uvs(const SubdivisionTopology& topology, std::span<const Vec2f> uvs,
                   std::vector<Vec2f>& out);

}  // namespace t3dv
