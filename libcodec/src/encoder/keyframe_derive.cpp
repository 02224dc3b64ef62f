#include "keyframe_derive.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "t3dv/internal/byte_codec.h"
#include "t3dv/internal/residual.h"
#include "t3dv/internal/rigid_transform.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/internal/subdivision.h"

namespace t3dv::encoder_detail {

std::vector<std::vector<std::uint32_t>> vertex_neighbours(const std::vector<Triangle>& tris,
                                                          std::size_t n) {
  std::vector<std::vector<std::uint32_t>> nb(n);
  for (const Triangle& t : tris) {
    for (int a = 0; a < 3; ++a) {
      nb[t[a]].push_back(t[(a + 1) % 3]);
      nb[t[a]].push_back(t[(a + 2) % 3]);
    }
  }
  for (auto& v : nb) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return nb;
}

namespace {

/// Jacobi smoothing of a displacement field: each pass, half own value, half neighbours' mean.
void smooth_field(std::vector<Vec3f>& d, const std::vector<std::vector<std::uint32_t>>& nb,
                  int passes) {
  std::vector<Vec3f> next(d.size());
  for (int r = 0; r < passes; ++r) {
    for (std::size_t v = 0; v < d.size(); ++v) {
      if (nb[v].empty()) {
        next[v] = d[v];
        continue;
      }
      Vec3f s = Vec3f::Zero();
      for (std::uint32_t u : nb[v]) s += d[u];
      next[v] = 0.5f * d[v] + 0.5f * s / float(nb[v].size());
    }
    d.swap(next);
  }
}

/// Balances the chords: a triangle whose corners lie on a curved surface cuts inside it (the
/// base's triangulation laid onto a new surface). Each round moves every vertex by the mean
/// offset from its triangles' sample points (centroid, edge midpoints) to their closest surface
/// points, a Jacobi step towards the triangles' least-squares fit of the surface.
template <class Each>
void balance_chords(std::vector<Vec3f>& p, const std::vector<Triangle>& triangles,
                    const SurfaceTarget& target, int rounds, const Each& each) {
  std::vector<std::array<Vec3f, 4>> off(triangles.size());
  // Each sample's answer of the round before: a hint only speeds the query up (same answer).
  std::vector<std::array<TriangleIndex, 4>> hint(triangles.size());
  std::vector<Vec3f> acc(p.size());
  std::vector<float> cnt(p.size());
  for (int r = 0; r < rounds; ++r) {
    each(triangles.size(), [&](std::size_t t) {
      const Triangle& tri = triangles[t];
      const Vec3f a = p[tri[0]], b = p[tri[1]], c = p[tri[2]];
      const Vec3f s[4] = {(a + b + c) / 3.0f, 0.5f * (a + b), 0.5f * (b + c), 0.5f * (c + a)};
      for (int k = 0; k < 4; ++k) {
        const SurfaceHit h = target.closest(s[k], hint[t][k]);
        hint[t][k] = h.triangle;
        off[t][k] = h.point - s[k];
      }
    });
    std::fill(acc.begin(), acc.end(), Vec3f::Zero());
    std::fill(cnt.begin(), cnt.end(), 0.0f);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const Triangle& tri = triangles[t];
      for (int k = 0; k < 3; ++k) {
        acc[tri[k]] += off[t][0] + off[t][1 + k] + off[t][1 + (k + 2) % 3];
        cnt[tri[k]] += 3;
      }
    }
    for (std::size_t v = 0; v < p.size(); ++v)
      if (cnt[v] > 0) p[v] += acc[v] / cnt[v];
  }
}

}  // namespace

Result<std::vector<Vec3f>> move_onto(std::vector<Vec3f> p, const std::vector<Triangle>& triangles,
                                     const Mesh& source, const SurfaceTarget& target,
                                     const DeriveOptions& o) {
  const auto nb = vertex_neighbours(triangles, p.size());
  std::vector<Vec3f> d(p.size()), pull(p.size());
  std::vector<float> pulls(p.size());
  std::vector<std::uint32_t> nearest(source.positions.size());
  Mesh moved;
  moved.triangles = triangles;
  // The closest-point queries run in parallel, each writing its own slot; the pulls are summed
  // in source-vertex order afterwards, so the result does not depend on the thread count.
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  auto each = [&](std::size_t n, const auto& body) {
    arena.execute([&] { tbb::parallel_for(std::size_t(0), n, body); });
  };
  // Each query's answer of the round before, as its hint: the same answer, found sooner.
  std::vector<TriangleIndex> on_target(p.size()), on_moved(source.positions.size());
  for (int r = 0; r < o.rounds; ++r) {
    each(p.size(), [&](std::size_t v) {
      const SurfaceHit h = target.closest(p[v], on_target[v]);
      on_target[v] = h.triangle;
      d[v] = h.point - p[v];
    });
    if (o.two_sided) {
      moved.positions = p;
      T3DV_ASSIGN_OR_RETURN(SurfaceTarget back, SurfaceTarget::build(moved));
      each(source.positions.size(), [&](std::size_t i) {
        const Vec3f& t = source.positions[i];
        on_moved[i] = back.closest(t, on_moved[i]).triangle;
        const Triangle& tri = triangles[on_moved[i].value()];
        std::uint32_t best = tri[0];
        for (std::uint32_t c : tri)
          if ((p[c] - t).squaredNorm() < (p[best] - t).squaredNorm()) best = c;
        nearest[i] = best;
      });
      std::fill(pull.begin(), pull.end(), Vec3f::Zero());
      std::fill(pulls.begin(), pulls.end(), 0.0f);
      for (std::size_t i = 0; i < nearest.size(); ++i) {
        pull[nearest[i]] += source.positions[i] - p[nearest[i]];
        pulls[nearest[i]] += 1;
      }
      for (std::size_t v = 0; v < p.size(); ++v)
        if (pulls[v] > 0) d[v] = 0.5f * d[v] + 0.5f * pull[v] / pulls[v];
    }
    smooth_field(d, nb, o.smooth);
    for (std::size_t v = 0; v < p.size(); ++v) p[v] += d[v];
  }
  if (o.project)
    each(p.size(), [&](std::size_t v) { p[v] = target.closest(p[v], on_target[v]).point; });
  balance_chords(p, triangles, target, o.balance_rounds, each);
  return p;
}

namespace {

/// Codes of the displacement from `posed` to `wanted`, in vertex order so that each code's
/// difference from its prediction stays within the record's range; weld duplicates take their
/// root's code, so that the derived rest welds as the base does.
std::vector<std::array<std::int32_t, 3>> displacement_codes(const EncodedKeyframe& base,
                                                            const std::vector<Vec3f>& posed,
                                                            const std::vector<Vec3f>& wanted,
                                                            float step) {
  const std::size_t n = base.rest.size();
  const LowerNeighbours lower = lower_neighbours(base.triangles, n);
  std::vector<std::array<std::int32_t, 3>> codes(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t root = base.weld[v];
    for (int c = 0; c < 3; ++c) {
      std::int64_t q =
          root < v ? codes[root][c] : std::llround(double(wanted[v][c] - posed[v][c]) / step);
      q = std::clamp<std::int64_t>(q, -kDerivedMaxUnits, kDerivedMaxUnits);
      const std::int64_t pred = predicted_code(lower, codes, v, c);
      codes[v][c] = std::int32_t(pred + std::clamp<std::int64_t>(q - pred, -32767, 32767));
    }
  }
  return codes;
}

}  // namespace

Result<EncodedKeyframe> derive_keyframe(const EncodedKeyframe& base, std::uint32_t base_index,
                                        FrameIndex frame, const Mesh& source,
                                        const SurfaceTarget& target, const FrameResult& fit,
                                        const DeriveOptions& o) {
  const std::vector<RigidTransform> transforms = dequantize_transforms(fit.record);
  std::vector<Vec3f> skinned;
  skin_keyframe(base, transforms, skinned);
  T3DV_ASSIGN_OR_RETURN(std::vector<Vec3f> moved,
                        move_onto(skinned, base.triangles, source, target, o));
  DerivedKeyframeRecord record;
  record.base_keyframe = base_index;
  record.step = o.step_m;
  record.transforms = fit.record;
  // Each bone's pivot moves with its bone: the posed mesh's bones turn about where they are.
  for (std::size_t n = 0; n < transforms.size(); ++n)
    record.pivots.push_back(base.skin.bone_pivots[n] + transforms[n].translation);
  record.codes = displacement_codes(base, skinned, moved, o.step_m);

  EncodedKeyframe kf;
  kf.frame = frame;
  kf.bones_frame = base.bones_frame.valid() ? base.bones_frame : base.frame;
  kf.derived_from = base_index;
  T3DV_ASSIGN_OR_RETURN(kf.kdrv, encode_derived_keyframe(record, base.triangles));
  kf.rest.resize(base.rest.size());
  derived_rest(base.rest, base.skin, record, kf.rest);
  kf.triangles = base.triangles;
  kf.weld = weld_classes(kf.rest);
  if (base.subdivision)
    kf.subdivision =
        std::make_shared<const SubdivisionTopology>(subdivision_topology(kf.triangles, kf.weld));
  kf.skin = base.skin;
  kf.skin.bone_pivots = record.pivots;
  kf.rest_normals.resize(kf.rest.size());
  weld_normals(kf.rest, kf.triangles, kf.weld, kf.rest_normals);
  kf.adjacency = base.adjacency;
  kf.bone_samples = base.bone_samples;
  for (std::uint32_t v = 0; v < kf.rest.size(); ++v)
    if (kf.weld[v] == v && v % 16 == 0) kf.sample.push_back(v);
  return kf;
}

Result<std::vector<std::uint8_t>> derived_payload(const EncodedKeyframe& kf,
                                                  std::uint32_t base_number) {
  if (!kf.is_derived() || kf.kdrv.size() < kDerivedPrefixBytes)
    return internal_error("derived_payload: not a derived keyframe");
  std::vector<std::uint8_t> out = kf.kdrv;
  byte_codec::store_u32(out.data(), base_number);
  return out;
}

}  // namespace t3dv::encoder_detail
