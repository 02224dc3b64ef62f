// fit_node_transforms: per-bone point-to-plane ICP, neighbour fill-in for weak bones, then a
// joint refinement under the blended skinning; errors measured on the decoder's exact path.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Cholesky>

#include "geometry.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {

using fitting_detail::finite;
using fitting_detail::Motion;
using fitting_detail::to_motion;
using fitting_detail::to_transform;
using V3 = Eigen::Vector3d;
using M6 = Eigen::Matrix<double, 6, 6>;
using V6 = Eigen::Matrix<double, 6, 1>;

std::vector<Vec3f> skin_as_decoded(std::span<const Vec3f> rest, const SkinBinding& binding,
                                   std::span<const RigidTransform> transforms,
                                   float translation_step) {
  std::vector<BoneMatrix> mats(binding.bone_count());
  for (std::size_t b = 0; b < mats.size(); ++b) {
    RigidTransform t;
    t.rotation = dequantize_rotation(quantize_rotation(transforms[b].rotation));
    t.translation = transforms[b].translation;
    if (translation_step > 0) {
      for (int k = 0; k < 3; ++k) {
        t.translation[k] = std::nearbyint(t.translation[k] / translation_step) * translation_step;
      }
    }
    mats[b] = bone_matrix(t, binding.bone_pivots[b]);
  }
  std::vector<Vec3f> out(rest.size());
  skin_positions(rest, binding, mats, out);
  return out;
}

namespace {

struct Errors {
  double sum = 0, mean = 0, rms = 0, max = 0;
};

/// The errors of `transforms` over the vertices `eval`. With a finite `stop_above`, the
/// measurement stops once the sum of distances exceeds it (the mean is then a lower bound).
Errors measure(std::span<const Vec3f> rest, const SkinBinding& binding, const SurfaceTarget& target,
               std::span<const RigidTransform> transforms, const FitOptions& o,
               const std::vector<std::uint32_t>& eval,
               double stop_above = std::numeric_limits<double>::infinity()) {
  const std::vector<Vec3f> skinned = skin_as_decoded(rest, binding, transforms, o.translation_step);
  Errors e;
  for (std::uint32_t v : eval) {
    const double d = target.closest(skinned[v]).distance;
    e.sum += d;
    e.rms += d * d;
    e.max = std::max(e.max, d);
    if (e.sum > stop_above) break;
  }
  const double n = double(std::max<std::size_t>(eval.size(), 1));
  e.mean = e.sum / n;
  e.rms = std::sqrt(e.rms / n);
  return e;
}

/// Rotation of the small angle-axis vector w.
Eigen::Matrix3d exp_rotation(const V3& w) {
  const double a = w.norm();
  if (!(a > 1e-15)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Matrix3d skew(const V3& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Normal equations of one bone's damped Gauss-Newton step about its moved pivot.
struct Step {
  M6 H = M6::Zero();
  V6 g = V6::Zero();
  double s_rot = 0, s_tr = 0;  // data stiffness scales (Σ w²|x − c'|², Σ w²)
  int rows = 0;
  /// A point-to-plane row: weight w of the bone in the vertex, x = the bone's image of the
  /// vertex, c = the moved pivot, n = target normal, r = signed residual of the blended vertex.
  void plane(double w, const V3& x, const V3& c, const V3& n, double r) {
    V6 j;
    j.head<3>() = w * (x - c).cross(n);
    j.tail<3>() = w * n;
    H.noalias() += j * j.transpose();
    g.noalias() += j * r;
    s_rot += w * w * (x - c).squaredNorm();
    s_tr += w * w;
    ++rows;
  }
  /// A point-to-point prior with weight lambda: x should move to y.
  void point(double lambda, const V3& x, const V3& c, const V3& y) {
    Eigen::Matrix<double, 3, 6> j;
    j.leftCols<3>() = -skew(x - c);
    j.rightCols<3>() = Eigen::Matrix3d::Identity();
    H.noalias() += lambda * j.transpose() * j;
    g.noalias() += lambda * j.transpose() * (x - y);
  }
  /// Solves with damping (and extra damping of the rotation about `axis`, if non-zero);
  /// false when the system is unusable.
  bool solve(double damping, double twist, const V3& axis, V6& delta) {
    if (rows < 6) return false;
    M6 A = H;
    const double sr = std::max(s_rot, 1e-12), st = std::max(s_tr, 1e-12);
    for (int k = 0; k < 3; ++k) {
      A(k, k) += damping * sr;
      A(k + 3, k + 3) += damping * st;
    }
    if (axis.squaredNorm() > 0) A.topLeftCorner<3, 3>() += twist * sr * axis * axis.transpose();
    delta = -A.ldlt().solve(g);
    return delta.allFinite();
  }
};

/// Trust region: steps are scaled down to at most ~8.6° and 3 cm, so one bad set of
/// correspondences cannot throw a bone far away (a later pass then rejects or corrects it).
constexpr double kMaxStepRotation = 0.3, kMaxStepTranslation = 0.06;

void apply_step(Motion& m, V6 d) {
  const double k = std::max(
      {1.0, d.head<3>().norm() / kMaxStepRotation, d.tail<3>().norm() / kMaxStepTranslation});
  d /= k;
  m.R = exp_rotation(d.head<3>()) * m.R;
  // Orthonormalise against drift.
  Eigen::Quaterniond q(m.R);
  q.normalize();
  m.R = q.toRotationMatrix();
  m.t += d.tail<3>();
}

/// Median by nth_element on a copy.
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
  return v[mid];
}

/// Mean rigid motion of several about `pivot`: sign-aligned quaternion mean and the mean image
/// of the pivot.
Motion mean_motion(const std::vector<const Motion*>& ms, const V3& pivot) {
  Eigen::Vector4d acc = Eigen::Vector4d::Zero();
  Eigen::Quaterniond first;
  V3 img = V3::Zero();
  for (std::size_t i = 0; i < ms.size(); ++i) {
    Eigen::Quaterniond q(ms[i]->R);
    if (i == 0) first = q;
    if (q.coeffs().dot(first.coeffs()) < 0) q.coeffs() = -q.coeffs();
    acc += q.coeffs();
    img += ms[i]->apply(pivot);
  }
  Motion m;
  m.c = pivot;
  Eigen::Quaterniond q;
  q.coeffs() = acc.normalized();
  m.R = q.toRotationMatrix();
  m.t = img / double(ms.size()) - pivot;
  return m;
}

}  // namespace

Result<FrameFit> fit_node_transforms(std::span<const Vec3f> rest, const SkinBinding& binding,
                                     const SurfaceTarget& target,
                                     std::span<const RigidTransform> initial, const FitOptions& o) {
  // --- checks ---
  if (rest.empty()) return invalid_argument("fit_node_transforms: no rest vertex");
  if (o.sample_budget < 1 || o.bone_iterations < 0 || o.joint_iterations < 0 ||
      o.bone_iterations > 100 || o.joint_iterations > 100 || !(o.outlier_factor > 0) ||
      !(o.min_outlier_distance >= 0) || !(o.max_distance > 0) || !(o.damping >= 0) ||
      !(o.twist_damping >= 0) || !(o.neighbour_weight >= 0) || !(o.translation_step >= 0) ||
      !std::isfinite(o.normal_agreement) || !std::isfinite(o.translation_step)) {
    return invalid_argument("fit_node_transforms: options out of range");
  }
  if (Status s = validate_skin_binding(binding, rest.size()); !s.ok()) {
    return invalid_argument("fit_node_transforms: " + s.message());
  }
  const std::size_t B = binding.bone_count();
  if (initial.size() != B) {
    return invalid_argument("fit_node_transforms: " + std::to_string(initial.size()) +
                            " initial transforms for " + std::to_string(B) + " bones");
  }
  for (std::size_t v = 0; v < rest.size(); ++v) {
    if (!finite(rest[v])) {
      return invalid_argument("fit_node_transforms: rest vertex " + std::to_string(v) +
                              " is not finite");
    }
  }
  for (std::size_t b = 0; b < B; ++b) {
    const Quat& q = initial[b].rotation;
    if (!finite(initial[b].translation) || !std::isfinite(q.w) || !std::isfinite(q.x) ||
        !std::isfinite(q.y) || !std::isfinite(q.z) ||
        !(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z > 1e-12f)) {
      return invalid_argument("fit_node_transforms: initial transform " + std::to_string(b) +
                              " is not a finite rotation and translation");
    }
  }
  const bool use_normals = !o.rest_normals.empty();
  if (use_normals && o.rest_normals.size() != rest.size()) {
    return invalid_argument("fit_node_transforms: rest_normals size differs from rest");
  }
  if (use_normals) {
    for (const Vec3f& n : o.rest_normals) {
      if (!finite(n)) return invalid_argument("fit_node_transforms: non-finite rest normal");
    }
  }
  if (!o.adjacency.empty()) {
    if (o.adjacency.size() != B) {
      return invalid_argument("fit_node_transforms: adjacency size differs from the bone count");
    }
    for (const auto& a : o.adjacency) {
      for (std::uint16_t j : a) {
        if (j >= B) return invalid_argument("fit_node_transforms: adjacency names a missing bone");
      }
    }
  }

  // --- bones: dominant vertices, adjacency, pivots, twist axes ---
  const std::size_t N = rest.size();
  std::vector<std::uint16_t> dom(N);
  std::vector<std::vector<std::uint32_t>> owned(B), strong(B);
  for (std::size_t v = 0; v < N; ++v) {
    int k = 0;
    for (int s = 1; s < kMaxBonesPerVertex; ++s) {
      if (binding.weights[v][std::size_t(s)] > binding.weights[v][std::size_t(k)]) k = s;
    }
    dom[v] = binding.bones[v][std::size_t(k)];
    owned[dom[v]].push_back(std::uint32_t(v));
    if (binding.weights[v][std::size_t(k)] >= (kSkinWeightSum * 3) / 4) {
      strong[dom[v]].push_back(std::uint32_t(v));
    }
  }
  BoneAdjacency adj(B);
  if (!o.adjacency.empty()) {
    for (std::size_t b = 0; b < B; ++b) {
      adj[b] = o.adjacency[b];
      std::sort(adj[b].begin(), adj[b].end());
      adj[b].erase(std::unique(adj[b].begin(), adj[b].end()), adj[b].end());
      adj[b].erase(std::remove(adj[b].begin(), adj[b].end(), std::uint16_t(b)), adj[b].end());
    }
  } else {
    for (std::size_t v = 0; v < N; ++v) {
      for (int s = 0; s < kMaxBonesPerVertex; ++s) {
        for (int t = 0; t < kMaxBonesPerVertex; ++t) {
          const std::uint16_t a = binding.bones[v][std::size_t(s)];
          const std::uint16_t c = binding.bones[v][std::size_t(t)];
          if (a != c && binding.weights[v][std::size_t(s)] > 0 &&
              binding.weights[v][std::size_t(t)] > 0) {
            adj[a].push_back(c);
          }
        }
      }
    }
    for (auto& a : adj) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
  }
  std::vector<V3> pivot(B);
  for (std::size_t b = 0; b < B; ++b) pivot[b] = binding.bone_pivots[b].cast<double>();
  // A limb segment's axis: through its two neighbours' pivots, or from its one neighbour.
  std::vector<V3> axis(B, V3::Zero());
  for (std::size_t b = 0; b < B; ++b) {
    V3 a = V3::Zero();
    if (adj[b].size() == 2) a = pivot[adj[b][1]] - pivot[adj[b][0]];
    if (adj[b].size() == 1) a = pivot[b] - pivot[adj[b][0]];
    if (a.norm() > 1e-9) axis[b] = a.normalized();
  }

  // --- samples: an even stride over each bone's (preferably strongly) dominated vertices ---
  std::vector<std::vector<std::uint32_t>> samples(B);
  std::vector<std::uint32_t> all_samples;
  for (std::size_t b = 0; b < B; ++b) {
    const auto& pool = strong[b].size() >= o.min_samples_per_bone ? strong[b] : owned[b];
    if (pool.empty()) continue;
    std::size_t quota = std::size_t(double(o.sample_budget) * double(owned[b].size()) / double(N));
    quota = std::clamp<std::size_t>(
        quota, std::min<std::size_t>(o.min_samples_per_bone, pool.size()), pool.size());
    quota = std::max<std::size_t>(quota, 1);
    for (std::size_t j = 0; j < quota; ++j) {
      samples[b].push_back(
          pool[std::size_t((double(j) + 0.5) * double(pool.size()) / double(quota))]);
    }
    all_samples.insert(all_samples.end(), samples[b].begin(), samples[b].end());
  }
  std::sort(all_samples.begin(), all_samples.end());

  std::vector<Motion> M(B);
  for (std::size_t b = 0; b < B; ++b) M[b] = to_motion(initial[b], binding.bone_pivots[b]);
  auto rest_d = [&](std::uint32_t v) { return rest[v].cast<double>(); };
  const double cos_ok = double(o.normal_agreement);
  // 1 for a unit rest normal, 0 for a zero one (a vertex without triangles: no normal test).
  auto rn2 = [&](std::uint32_t v) { return double(o.rest_normals[v].squaredNorm()); };
  FrameFit fit;

  // The mean rotation of each bone's neighbours (sign-aligned quaternion mean), the target of a
  // pull on the bone's rotation. It fixes what the surface leaves free: the tilt and twist of a
  // short limb segment (tangential sliding), the rotation of a rounded tip.
  std::vector<Eigen::Matrix3d> prior_R(B, Eigen::Matrix3d::Identity());
  auto compute_prior = [&]() {
    for (std::size_t b = 0; b < B; ++b) {
      if (adj[b].empty()) continue;
      std::vector<const Motion*> ms;
      for (std::uint16_t n : adj[b]) ms.push_back(&M[n]);
      prior_R[b] = mean_motion(ms, pivot[b]).R;
    }
  };
  auto add_prior = [&](std::size_t b, Step& st, const V3&) {
    if (adj[b].empty() || !(o.neighbour_weight > 0) || st.rows == 0) return;
    const Eigen::AngleAxisd d(prior_R[b] * M[b].R.transpose());
    const V3 phi = d.angle() * d.axis();
    const double lambda = double(o.neighbour_weight) * st.s_rot;
    st.H.topLeftCorner<3, 3>() += lambda * Eigen::Matrix3d::Identity();
    st.g.head<3>() -= lambda * phi;
  };

  // --- phase 0: robust start. A wrong node match (left/right limbs look alike to SIM) gives a
  // bone a start far from its surface; each bone keeps the best of its own start, its
  // neighbours' mean start and the bones' median translation, scored on a few samples. ---
  if (o.robust_start && B > 1) {
    std::vector<double> tx(B), ty(B), tz(B);
    for (std::size_t b = 0; b < B; ++b) {
      tx[b] = M[b].t.x();
      ty[b] = M[b].t.y();
      tz[b] = M[b].t.z();
    }
    const V3 med(median(tx), median(ty), median(tz));
    const double cap = 0.05;
    auto score = [&](std::size_t b, const Motion& m) {
      double sum = 0;
      const std::size_t n = std::min<std::size_t>(samples[b].size(), 16);
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint32_t v = samples[b][j * samples[b].size() / n];
        const V3 x = m.apply(rest_d(v));
        const SurfaceHit h = target.closest(x.cast<float>());
        const bool facing =
            !use_normals || (m.R * o.rest_normals[v].cast<double>()).dot(h.normal.cast<double>()) >=
                                cos_ok * rn2(v);
        sum += facing ? std::min(double(h.distance), cap) : cap;
      }
      return sum;
    };
    const std::vector<Motion> start = M;
    for (std::size_t b = 0; b < B; ++b) {
      if (samples[b].empty()) continue;
      std::vector<Motion> cands{start[b]};
      std::vector<const Motion*> ms;
      for (std::uint16_t n : adj[b]) ms.push_back(&start[n]);
      if (!ms.empty()) cands.push_back(mean_motion(ms, pivot[b]));
      Motion g;
      g.c = pivot[b];
      g.t = med;
      cands.push_back(g);
      double best = score(b, cands[0]);
      for (std::size_t c = 1; c < cands.size(); ++c) {
        const double sc = score(b, cands[c]);
        if (sc < 0.8 * best) {  // a clear improvement only: keep the given start otherwise
          best = sc;
          M[b] = cands[c];
        }
      }
    }
  }

  // --- phase 1: per-bone rigid ICP ---
  std::vector<char> weak(B, 1);
  struct Corr {
    V3 x, q, n;
    double d, w;
  };
  // A bone's fitting window: its own samples and every other sample of its neighbours (at half
  // weight). A limb segment alone is a short ring whose tilt the surface barely constrains; with
  // its neighbours it is a piece of limb, and a large motion converges.
  std::vector<std::vector<std::pair<std::uint32_t, double>>> window(B);
  for (std::size_t b = 0; b < B; ++b) {
    for (std::uint32_t v : samples[b]) window[b].push_back({v, 1.0});
    if (!o.neighbour_window) continue;
    for (std::uint16_t n : adj[b]) {
      for (std::size_t j = 0; j < samples[n].size(); j += 2) {
        window[b].push_back({samples[n][j], 0.5});
      }
    }
  }
  std::vector<Corr> corr;
  std::vector<double> dists;
  // Each window sample's last closest triangle: the next pass's query starts from it.
  std::vector<std::vector<TriangleIndex>> hint(B);
  for (std::size_t b = 0; b < B; ++b) hint[b].resize(window[b].size());
  // Each pass scores the current transforms (mean distance capped at `cap`, rejected
  // correspondences counting as `cap`); a bone whose score got worse goes back to its previous
  // transform and stops. The last pass only scores.
  const double cap = double(o.max_distance) / 3;
  std::vector<double> last_score(B, INFINITY);
  std::vector<Motion> last_motion = M;
  std::vector<char> done(B, 0);
  for (int it = 0; it <= o.bone_iterations && o.bone_iterations > 0; ++it) {
    ++fit.iterations;
    compute_prior();
    for (std::size_t b = 0; b < B; ++b) {
      if (done[b]) continue;
      corr.clear();
      dists.clear();
      double score = 0;
      for (std::size_t j = 0; j < window[b].size(); ++j) {
        const auto& [v, w] = window[b][j];
        const V3 x = M[b].apply(rest_d(v));
        const SurfaceHit h = target.closest(x.cast<float>(), hint[b][j]);
        hint[b][j] = h.triangle;
        const V3 n = h.normal.cast<double>();
        if ((use_normals && (M[b].R * o.rest_normals[v].cast<double>()).dot(n) < cos_ok * rn2(v)) ||
            !(h.distance <= o.max_distance)) {
          score += w * cap;
          continue;
        }
        score += w * std::min(double(h.distance), cap);
        corr.push_back({x, h.point.cast<double>(), n, double(h.distance), w});
        dists.push_back(double(h.distance));
      }
      if (score > last_score[b]) {
        M[b] = last_motion[b];
        done[b] = 1;
        continue;
      }
      last_score[b] = score;
      last_motion[b] = M[b];
      if (it == o.bone_iterations) continue;
      const double cut =
          std::max(double(o.outlier_factor) * median(dists), double(o.min_outlier_distance));
      Step st;
      const V3 c = M[b].c + M[b].t;
      for (const Corr& k : corr) {
        if (k.d > cut) continue;
        st.plane(std::sqrt(k.w), k.x, c, k.n, std::sqrt(k.w) * k.n.dot(k.x - k.q));
      }
      // Too few accepted correspondences to trust a 6-DoF solve: neighbours decide.
      const int need = std::max<int>(
          6, int(std::min<std::size_t>(o.min_samples_per_bone, samples[b].size() / 2)));
      weak[b] = st.rows < need ? 1 : 0;
      V6 d;
      const V3 ax = M[b].R * axis[b];
      if (!weak[b]) add_prior(b, st, c);
      if (!weak[b] && st.solve(double(o.damping), double(o.twist_damping), ax, d)) {
        apply_step(M[b], d);
      }
    }
  }
  if (o.bone_iterations == 0) std::fill(weak.begin(), weak.end(), 0);
  // Weak bones take their (non-weak) neighbours' mean motion, spreading outward in passes.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t b = 0; b < B; ++b) {
      if (!weak[b]) continue;
      std::vector<const Motion*> ms;
      for (std::uint16_t n : adj[b]) {
        if (!weak[n]) ms.push_back(&M[n]);
      }
      if (ms.empty()) continue;
      M[b] = mean_motion(ms, pivot[b]);
      weak[b] = 0;
      changed = true;
    }
  }

  // --- phase 2: joint refinement under the blended skinning (block Gauss-Seidel) ---
  std::vector<V3> x(N);
  std::vector<std::vector<std::pair<std::uint32_t, double>>> influenced(B);  // (sample slot, w)
  for (std::size_t i = 0; i < all_samples.size(); ++i) {
    const std::uint32_t v = all_samples[i];
    for (int s = 0; s < kMaxBonesPerVertex; ++s) {
      const std::uint16_t w = binding.weights[v][std::size_t(s)];
      if (w > 0) {
        influenced[binding.bones[v][std::size_t(s)]].push_back(
            {std::uint32_t(i), double(w) / double(kSkinWeightSum)});
      }
    }
  }
  std::vector<V3> xs(all_samples.size()), qs(all_samples.size()), ns(all_samples.size());
  std::vector<char> ok(all_samples.size());
  // Hints for the joint passes: each sample's last triangle in its own bone's window (a
  // bone's own samples open its window).
  std::vector<TriangleIndex> joint_hint(all_samples.size());
  {
    std::vector<TriangleIndex> by_vertex(N);
    for (std::size_t b = 0; b < B; ++b) {
      for (std::size_t j = 0; j < samples[b].size(); ++j) by_vertex[samples[b][j]] = hint[b][j];
    }
    for (std::size_t i = 0; i < all_samples.size(); ++i) joint_hint[i] = by_vertex[all_samples[i]];
  }
  double joint_score = INFINITY;
  std::vector<Motion> joint_motion = M;
  for (int it = 0; it <= o.joint_iterations && o.joint_iterations > 0 && !all_samples.empty();
       ++it) {
    ++fit.iterations;
    dists.clear();
    double score = 0;
    std::vector<double> dd(all_samples.size());
    for (std::size_t i = 0; i < all_samples.size(); ++i) {
      const std::uint32_t v = all_samples[i];
      V3 p = V3::Zero();
      for (int s = 0; s < kMaxBonesPerVertex; ++s) {
        const std::uint16_t w = binding.weights[v][std::size_t(s)];
        if (w > 0) {
          p += (double(w) / double(kSkinWeightSum)) *
               M[binding.bones[v][std::size_t(s)]].apply(rest_d(v));
        }
      }
      xs[i] = p;
      const SurfaceHit h = target.closest(p.cast<float>(), joint_hint[i]);
      joint_hint[i] = h.triangle;
      qs[i] = h.point.cast<double>();
      ns[i] = h.normal.cast<double>();
      dd[i] = double(h.distance);
      ok[i] = h.distance <= o.max_distance &&
              (!use_normals ||
               (M[dom[v]].R * o.rest_normals[v].cast<double>()).dot(ns[i]) >= cos_ok * rn2(v));
      if (ok[i]) dists.push_back(dd[i]);
      score += ok[i] ? std::min(dd[i], cap) : cap;
    }
    // The same rule as the per-bone passes, for the whole sweep; the last pass only scores.
    if (score > joint_score) {
      M = joint_motion;
      break;
    }
    joint_score = score;
    joint_motion = M;
    if (it == o.joint_iterations) break;
    const double cut =
        std::max(double(o.outlier_factor) * median(dists), double(o.min_outlier_distance));
    for (std::size_t i = 0; i < all_samples.size(); ++i) ok[i] = ok[i] && dd[i] <= cut;
    compute_prior();
    for (std::size_t b = 0; b < B; ++b) {
      Step st;
      const V3 c = M[b].c + M[b].t;
      for (const auto& [i, w] : influenced[b]) {
        if (!ok[i]) continue;
        const V3 xb = M[b].apply(rest_d(all_samples[i]));
        st.plane(w, xb, c, ns[i], ns[i].dot(xs[i] - qs[i]));
      }
      add_prior(b, st, c);
      V6 d;
      if (!st.solve(double(o.damping), double(o.twist_damping), M[b].R * axis[b], d)) continue;
      const Motion old = M[b];
      apply_step(M[b], d);
      for (const auto& [i, w] : influenced[b]) {
        const V3 p = rest_d(all_samples[i]);
        xs[i] += w * (M[b].apply(p) - old.apply(p));
      }
    }
  }

  // --- result, measured on the decoder's path; never worse than the start ---
  fit.transforms.resize(B);
  for (std::size_t b = 0; b < B; ++b) fit.transforms[b] = to_transform(M[b]);
  std::vector<std::uint32_t> eval;
  if (o.error_vertices == 0 || o.error_vertices >= N) {
    eval.resize(N);
    std::iota(eval.begin(), eval.end(), 0u);
  } else {
    for (std::size_t j = 0; j < o.error_vertices; ++j) {
      eval.push_back(std::uint32_t((double(j) + 0.5) * double(N) / double(o.error_vertices)));
    }
  }
  std::vector<RigidTransform> start(initial.begin(), initial.end());
  for (RigidTransform& t : start) t.rotation = normalized(t.rotation);
  Errors e = measure(rest, binding, target, fit.transforms, o, eval);
  // Partial sums of distances only grow, so once the start's sum passes the fit's the start is
  // known to be worse (the same decision as the full sum gives).
  const Errors e0 = measure(rest, binding, target, start, o, eval,
                            o.exact_start_error ? std::numeric_limits<double>::infinity() : e.sum);
  if (!(e.mean <= e0.mean)) {
    fit.transforms = start;
    e = e0;
  }
  fit.mean_error = e.mean;
  fit.rms_error = e.rms;
  fit.max_error = e.max;
  fit.initial_mean_error = e0.mean;
  return fit;
}

}  // namespace t3dv
