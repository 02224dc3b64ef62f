// Narrow-band marching tetrahedra over the body field.
//
// The field is f(p) = smin_k(d_(1), d_(2), ...), a chain of the polynomial smooth minimum
// smin(a, b) = min(a, b) - max(k - |a - b|, 0)^2 / (4k) over the primitive distances sorted in
// increasing order (ties by index). Each smin step takes a convex combination of gradients, so f
// is 1-Lipschitz like the primitive distances. Sorting makes f exactly independent of distant
// primitives: once a distance exceeds the running value by k, it and all later ones change
// nothing (bit for bit). That lets each 4x4x4-cell block evaluate only the primitives that can
// matter there, while every grid vertex still gets the same value from any block.
#include "mesher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace t3dv::synth {
namespace {

constexpr int kBlock = 4;  // cells per block side
constexpr int kMaxPrims = 64;

inline double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

// Field from a candidate subset; `part` gets the nearest primitive's part.
double field_subset(const std::vector<Primitive>& prims, const std::uint8_t* cand, int n,
                    const Vec3& p, double k, int* part) {
  if (n <= 0) return std::numeric_limits<double>::infinity();
  double d[kMaxPrims] = {};
  std::uint8_t idx[kMaxPrims] = {};
  for (int i = 0; i < n; ++i) {
    d[i] = prims[cand[i]].distance(p);
    idx[i] = cand[i];
    // Insertion sort by (distance, index): a handful of candidates.
    for (int j = i; j > 0 && (d[j] < d[j - 1] || (d[j] == d[j - 1] && idx[j] < idx[j - 1])); --j) {
      std::swap(d[j], d[j - 1]);
      std::swap(idx[j], idx[j - 1]);
    }
  }
  if (part) *part = prims[idx[0]].part;
  double r = d[0];
  for (int i = 1; i < n; ++i) {
    if (d[i] >= r + k) break;  // nothing further contributes
    r = smin(r, d[i], k);
  }
  return r;
}

// The 6 Kuhn tetrahedra of a cube (corners as bit masks x=1, y=2, z=4), each a monotone path
// 0 -> e_a -> e_a + e_b -> 7, stored positively oriented; and per tetrahedron and sign case the
// iso-triangles as pairs of local corner indices, oriented so normals point to f > 0.
struct TetTables {
  std::array<std::array<int, 4>, 6> tets;
  // tris[tet][case]: up to 2 triangles, each 3 edges (a, b) of local corners; count in n.
  struct Case {
    int n = 0;
    std::array<std::array<std::array<int, 2>, 3>, 2> tri;
  };
  std::array<std::array<Case, 16>, 6> cases;

  TetTables() {
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    auto corner = [](int m) { return Vec3(m & 1, (m >> 1) & 1, (m >> 2) & 1); };
    for (int t = 0; t < 6; ++t) {
      std::array<int, 4> v{0, 1 << perms[t][0], (1 << perms[t][0]) | (1 << perms[t][1]), 7};
      const double det = (corner(v[1]) - corner(v[0]))
                             .cross(corner(v[2]) - corner(v[0]))
                             .dot(corner(v[3]) - corner(v[0]));
      if (det < 0) std::swap(v[1], v[2]);
      tets[t] = v;
      for (int c = 0; c < 16; ++c) {
        Case& cs = cases[t][c];
        std::vector<int> in, out;
        for (int i = 0; i < 4; ++i) ((c >> i) & 1 ? in : out).push_back(i);
        std::vector<std::array<std::array<int, 2>, 3>> tris;
        if (in.size() == 1) {
          const int a = in[0];
          tris.push_back({{{a, out[0]}, {a, out[1]}, {a, out[2]}}});
        } else if (in.size() == 3) {
          const int o = out[0];
          tris.push_back({{{in[0], o}, {in[1], o}, {in[2], o}}});
        } else if (in.size() == 2) {
          const int a = in[0], b = in[1], c2 = out[0], d = out[1];
          tris.push_back({{{a, c2}, {a, d}, {b, d}}});
          tris.push_back({{{a, c2}, {b, d}, {b, c2}}});
        }
        Vec3 dir = Vec3::Zero();  // from the inside corners to the outside ones
        for (int i : out) dir += corner(v[i]) / double(out.size());
        for (int i : in) dir -= corner(v[i]) / double(in.size());
        cs.n = int(tris.size());
        for (std::size_t k = 0; k < tris.size(); ++k) {
          auto tri = tris[k];
          auto mid = [&](const std::array<int, 2>& e) -> Vec3 {
            return (corner(v[e[0]]) + corner(v[e[1]])) * 0.5;
          };
          const Vec3 n = (mid(tri[1]) - mid(tri[0])).cross(mid(tri[2]) - mid(tri[0]));
          if (n.dot(dir) < 0) std::swap(tri[1], tri[2]);
          cs.tri[k] = tri;
        }
      }
    }
  }
};

const TetTables& tet_tables() {
  static const TetTables tables;
  return tables;
}

}  // namespace

double body_field(const std::vector<Primitive>& prims, const Vec3& p, double blend) {
  std::uint8_t all[kMaxPrims];
  const int n = int(std::min<std::size_t>(prims.size(), kMaxPrims));
  for (int i = 0; i < n; ++i) all[i] = std::uint8_t(i);
  return field_subset(prims, all, n, p, blend, nullptr);
}

RawMesh mesh_body(const std::vector<Primitive>& prims, const MesherOptions& opt) {
  RawMesh out;
  const int np = int(std::min<std::size_t>(prims.size(), kMaxPrims));
  if (np == 0) return out;
  const double h = opt.spacing, k = opt.blend;
  Vec3 lo = prims[0].box_min, hi = prims[0].box_max;
  for (int i = 1; i < np; ++i) {
    lo = lo.cwiseMin(prims[i].box_min);
    hi = hi.cwiseMax(prims[i].box_max);
  }
  // Outside the primitives' bounds by more than k the field is positive, so a margin of
  // k + 2h keeps every boundary grid value outside and the surface closed.
  lo -= Vec3::Constant(k + 2 * h);
  hi += Vec3::Constant(k + 2 * h);
  Vec3 origin;
  std::array<int, 3> n;
  for (int a = 0; a < 3; ++a) {
    origin[a] = h * (std::floor(lo[a] / h) - 1.0 + opt.offset[a]);
    n[a] = int(std::ceil((hi[a] - origin[a]) / h)) + 1;
  }
  const std::size_t nx = std::size_t(n[0]), ny = std::size_t(n[1]), nz = std::size_t(n[2]);
  auto vid = [&](std::size_t i, std::size_t j, std::size_t l) { return (l * ny + j) * nx + i; };
  auto vpos = [&](std::size_t i, std::size_t j, std::size_t l) {
    return Vec3(origin.x() + h * double(i), origin.y() + h * double(j), origin.z() + h * double(l));
  };
  const float kUnset = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> value(nx * ny * nz, kUnset);
  const double snap = 0.08 * h;

  const TetTables& T = tet_tables();
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;
  edge_vertex.reserve(1 << 16);
  std::vector<double> dc(static_cast<std::size_t>(np));
  std::uint8_t all[kMaxPrims];
  for (int i = 0; i < np; ++i) all[i] = std::uint8_t(i);

  const int nbx = (n[0] - 1 + kBlock - 1) / kBlock, nby = (n[1] - 1 + kBlock - 1) / kBlock,
            nbz = (n[2] - 1 + kBlock - 1) / kBlock;
  std::uint8_t cand[kMaxPrims];
  for (int bz = 0; bz < nbz; ++bz) {
    for (int by = 0; by < nby; ++by) {
      for (int bx = 0; bx < nbx; ++bx) {
        const int c0[3] = {bx * kBlock, by * kBlock, bz * kBlock};
        const int c1[3] = {std::min(c0[0] + kBlock, n[0] - 1), std::min(c0[1] + kBlock, n[1] - 1),
                           std::min(c0[2] + kBlock, n[2] - 1)};
        const Vec3 bmin = vpos(std::size_t(c0[0]), std::size_t(c0[1]), std::size_t(c0[2]));
        const Vec3 bmax = vpos(std::size_t(c1[0]), std::size_t(c1[1]), std::size_t(c1[2]));
        const Vec3 centre = (bmin + bmax) * 0.5;
        const double hd = (bmax - bmin).norm() * 0.5 + 1e-6;
        // Quick reject by the primitives' boxes: far from every box the block is outside.
        double dmin = std::numeric_limits<double>::infinity();
        for (int i = 0; i < np; ++i) {
          dc[std::size_t(i)] = prims[std::size_t(i)].distance(centre);
          dmin = std::min(dmin, dc[std::size_t(i)]);
        }
        if (dmin - k * 0.25 * np > hd) continue;  // f >= dmin - np k / 4 > hd: all outside
        const double fc = field_subset(prims, all, np, centre, k, nullptr);
        if (std::abs(fc) > hd) continue;  // 1-Lipschitz: no sign change in the block
        int nc = 0;
        for (int i = 0; i < np; ++i) {
          if (dc[std::size_t(i)] - hd < dmin + hd + k + 1e-6) cand[nc++] = std::uint8_t(i);
        }
        for (int l = c0[2]; l <= c1[2]; ++l) {
          for (int j = c0[1]; j <= c1[1]; ++j) {
            for (int i = c0[0]; i <= c1[0]; ++i) {
              float& v = value[vid(std::size_t(i), std::size_t(j), std::size_t(l))];
              if (!std::isnan(v)) continue;
              double f =
                  field_subset(prims, cand, nc,
                               vpos(std::size_t(i), std::size_t(j), std::size_t(l)), k, nullptr);
              if (std::abs(f) < snap) f = f < 0 ? -snap : snap;
              v = float(f);
            }
          }
        }
        for (int l = c0[2]; l < c1[2]; ++l) {
          for (int j = c0[1]; j < c1[1]; ++j) {
            for (int i = c0[0]; i < c1[0]; ++i) {
              std::size_t cid[8];
              float cv[8];
              int inside = 0;
              for (int m = 0; m < 8; ++m) {
                cid[m] = vid(std::size_t(i + (m & 1)), std::size_t(j + ((m >> 1) & 1)),
                             std::size_t(l + ((m >> 2) & 1)));
                cv[m] = value[cid[m]];
                inside += cv[m] < 0;
              }
              if (inside == 0 || inside == 8) continue;
              auto edge_vertex_id = [&](int ma, int mb) {
                if (ma > mb) std::swap(ma, mb);  // lower corner first (mb = ma | dir)
                const std::uint64_t key = std::uint64_t(cid[ma]) * 8 + std::uint64_t(mb ^ ma);
                auto [it, fresh] =
                    edge_vertex.try_emplace(key, std::uint32_t(out.positions.size()));
                if (fresh) {
                  const Vec3 pa = vpos(std::size_t(i + (ma & 1)), std::size_t(j + ((ma >> 1) & 1)),
                                       std::size_t(l + ((ma >> 2) & 1)));
                  const Vec3 pb = vpos(std::size_t(i + (mb & 1)), std::size_t(j + ((mb >> 1) & 1)),
                                       std::size_t(l + ((mb >> 2) & 1)));
                  const double fa = cv[ma], fb = cv[mb];
                  const Vec3 p = pa + (pb - pa) * (fa / (fa - fb));
                  int part = 0;
                  field_subset(prims, cand, nc, p, k, &part);
                  out.positions.push_back(p);
                  out.vertex_part.push_back(std::uint8_t(part));
                }
                return it->second;
              };
              for (int t = 0; t < 6; ++t) {
                const auto& tet = T.tets[std::size_t(t)];
                int c = 0;
                for (int q = 0; q < 4; ++q) c |= (cv[tet[std::size_t(q)]] < 0 ? 1 : 0) << q;
                const TetTables::Case& cs = T.cases[std::size_t(t)][std::size_t(c)];
                for (int q = 0; q < cs.n; ++q) {
                  std::array<std::uint32_t, 3> tri;
                  for (int e = 0; e < 3; ++e) {
                    const auto& ed = cs.tri[std::size_t(q)][std::size_t(e)];
                    tri[std::size_t(e)] =
                        edge_vertex_id(tet[std::size_t(ed[0])], tet[std::size_t(ed[1])]);
                  }
                  out.triangles.push_back(tri);
                }
              }
            }
          }
        }
      }
    }
  }
  return out;
}

}  // namespace t3dv::synth
