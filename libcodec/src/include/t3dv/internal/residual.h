// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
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

#include "t3dv/internal/skinning.h"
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

/// A keyframe's weld classes arranged once per keyframe load for the per-frame normals below:
/// the weld roots, ranked by their number of corners (then by vertex), and per root the
/// triangles that add to its accumulator in the order weld_normals adds them (triangle order;
/// a triangle twice when two of its corners share the root), and per vertex the rank of its
/// root. Summing each root's list in order is the reference's sequence of float additions.
struct NormalPlan {
  struct Group {
    std::uint32_t corners;  ///< corners of each root of the group
    std::uint32_t roots;    ///< roots in the group (consecutive ranks)
  };
  std::uint32_t root_count = 0;
  std::vector<Group> groups;             ///< in rank order
  std::vector<std::uint32_t> incidence;  ///< triangle indices, rank by rank
  std::vector<std::uint32_t> root_rank;  ///< per vertex
  std::size_t bytes() const;
};

/// Precondition: triangle indices < weld.size(); weld as weld_classes returns it.
NormalPlan make_normal_plan(std::span<const Triangle> triangles,
                            std::span<const std::uint32_t> weld);

/// Working buffers of the padded weld_normals, reused across frames.
struct NormalScratch {
  std::vector<Vec3fPadded> faces;  ///< per triangle: cross(e1, e2)
  std::vector<Vec3fPadded> roots;  ///< per root rank (a multiple of 4 entries): unit normal
};

/// The bits of weld_normals(positions, triangles, weld, ·), per root rank, in scratch.roots
/// (vertex v's normal is scratch.roots[plan.root_rank[v]]): all face normals first, then each
/// root's sum in the reference's order, then the normalisation four roots at a time.
/// Preconditions: plan = make_normal_plan(triangles, weld); positions.size() == weld.size().
void weld_normals(std::span<const Vec3fPadded> positions, std::span<const Triangle> triangles,
                  const NormalPlan& plan, NormalScratch& scratch);

/// apply_residual's bits with the normals weld_normals(positions, ..., plan, normals) computed
/// from these positions: positions[v] += d_v · n_v, and out[v] = the displaced position.
/// Preconditions: positions, values and out have plan.root_rank.size() entries.
void apply_residual(std::span<Vec3fPadded> positions, const NormalPlan& plan,
                    const NormalScratch& normals, std::span<const std::int32_t> values, float step,
                    std::span<Vec3f> out);

/// out[v] = the normal of vertex v in `normals`. Precondition: out.size() == root_rank.size().
void gather_normals(const NormalPlan& plan, const NormalScratch& normals, std::span<Vec3f> out);

}  // namespace t3dv
