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

/// The arguments fit_node_transforms accepts: options in range, a valid binding, one finite
/// start per bone, finite rest vertices and normals, an adjacency naming existing bones.
Status check_fit_arguments(std::span<const Vec3f> rest, const SkinBinding& binding,
                           std::span<const RigidTransform> initial, const FitOptions& o) {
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
  return {};
}

/// What the fit knows of the bones before moving any: which bone dominates each vertex, the
/// bones' neighbours, pivots and limb axes.
struct BoneLayout {
  std::vector<std::uint16_t> dominant;                    // per vertex: its heaviest bone
  std::vector<std::vector<std::uint32_t>> owned, strong;  // per bone: the vertices it dominates
                                                          // (strong: with >= 3/4 of the weight)
  BoneAdjacency adj;                                      // sorted, unique, without the bone
  std::vector<V3> pivot;
  std::vector<V3> axis;  // a limb segment's unit axis, or zero
};

/// Each vertex's heaviest bone (the first of equal weights), and per bone the vertices it
/// dominates and those it dominates strongly: the latter follow that bone's motion almost
/// rigidly, so they are the per-bone ICP's preferred samples.
void assign_dominant_bones(const SkinBinding& binding, std::size_t N, BoneLayout& bones) {
  bones.dominant.resize(N);
  bones.owned.resize(binding.bone_count());
  bones.strong.resize(binding.bone_count());
  for (std::size_t v = 0; v < N; ++v) {
    int k = 0;
    for (int s = 1; s < kMaxBonesPerVertex; ++s) {
      if (binding.weights[v][std::size_t(s)] > binding.weights[v][std::size_t(k)]) k = s;
    }
    const std::uint16_t d = binding.bones[v][std::size_t(k)];
    bones.dominant[v] = d;
    bones.owned[d].push_back(std::uint32_t(v));
    if (binding.weights[v][std::size_t(k)] >= (kSkinWeightSum * 3) / 4) {
      bones.strong[d].push_back(std::uint32_t(v));
    }
  }
}

/// The bones' neighbours: the given adjacency cleaned up (sorted, unique, no self edge), or
/// else the bones that share a vertex with non-zero weights.
BoneAdjacency neighbour_bones(const SkinBinding& binding, std::size_t N, const FitOptions& o) {
  const std::size_t B = binding.bone_count();
  BoneAdjacency adj(B);
  if (!o.adjacency.empty()) {
    for (std::size_t b = 0; b < B; ++b) {
      adj[b] = o.adjacency[b];
      std::sort(adj[b].begin(), adj[b].end());
      adj[b].erase(std::unique(adj[b].begin(), adj[b].end()), adj[b].end());
      adj[b].erase(std::remove(adj[b].begin(), adj[b].end(), std::uint16_t(b)), adj[b].end());
    }
    return adj;
  }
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
  return adj;
}

BoneLayout describe_bones(const SkinBinding& binding, std::size_t N, const FitOptions& o) {
  const std::size_t B = binding.bone_count();
  BoneLayout bones;
  assign_dominant_bones(binding, N, bones);
  bones.adj = neighbour_bones(binding, N, o);
  bones.pivot.resize(B);
  for (std::size_t b = 0; b < B; ++b) bones.pivot[b] = binding.bone_pivots[b].cast<double>();
  // A limb segment's axis: through its two neighbours' pivots, or from its one neighbour. The
  // twist about it is what point-to-plane data constrain least, so the solve damps it.
  bones.axis.assign(B, V3::Zero());
  for (std::size_t b = 0; b < B; ++b) {
    const auto& adj = bones.adj[b];
    V3 a = V3::Zero();
    if (adj.size() == 2) a = bones.pivot[adj[1]] - bones.pivot[adj[0]];
    if (adj.size() == 1) a = bones.pivot[b] - bones.pivot[adj[0]];
    if (a.norm() > 1e-9) bones.axis[b] = a.normalized();
  }
  return bones;
}

/// The vertices the fit queries: per bone an even stride over its strongly dominated vertices
/// (over all it dominates when too few are strong), a share of `sample_budget` proportional to
/// the bone's vertex count and at least `min_samples_per_bone`; `all` is their sorted union.
struct Samples {
  std::vector<std::vector<std::uint32_t>> per_bone;
  std::vector<std::uint32_t> all;
};

Samples pick_samples(const BoneLayout& bones, std::size_t N, const FitOptions& o) {
  const std::size_t B = bones.owned.size();
  Samples samples;
  samples.per_bone.resize(B);
  for (std::size_t b = 0; b < B; ++b) {
    const auto& pool =
        bones.strong[b].size() >= o.min_samples_per_bone ? bones.strong[b] : bones.owned[b];
    if (pool.empty()) continue;
    std::size_t quota =
        std::size_t(double(o.sample_budget) * double(bones.owned[b].size()) / double(N));
    quota = std::clamp<std::size_t>(
        quota, std::min<std::size_t>(o.min_samples_per_bone, pool.size()), pool.size());
    quota = std::max<std::size_t>(quota, 1);
    auto& mine = samples.per_bone[b];
    for (std::size_t j = 0; j < quota; ++j) {
      mine.push_back(pool[std::size_t((double(j) + 0.5) * double(pool.size()) / double(quota))]);
    }
    samples.all.insert(samples.all.end(), mine.begin(), mine.end());
  }
  std::sort(samples.all.begin(), samples.all.end());
  return samples;
}

/// The vertices the result's errors are measured over: all, or an even stride of
/// `error_vertices` of them.
std::vector<std::uint32_t> error_vertices(std::size_t N, const FitOptions& o) {
  std::vector<std::uint32_t> eval;
  if (o.error_vertices == 0 || o.error_vertices >= N) {
    eval.resize(N);
    std::iota(eval.begin(), eval.end(), 0u);
  } else {
    for (std::size_t j = 0; j < o.error_vertices; ++j) {
      eval.push_back(std::uint32_t((double(j) + 0.5) * double(N) / double(o.error_vertices)));
    }
  }
  return eval;
}

/// The rigid motions of the bones as the fit moves them through its phases: robust start,
/// per-bone ICP, weak bones filled in from their neighbours, joint refinement. The phases share
/// the bones' layout, the samples and the last closest triangles (query hints).
class MotionFit {
 public:
  MotionFit(std::span<const Vec3f> rest, const SkinBinding& binding, const SurfaceTarget& target,
            std::span<const RigidTransform> initial, const FitOptions& o)
      : rest_(rest),
        binding_(binding),
        target_(target),
        o_(o),
        B_(binding.bone_count()),
        N_(rest.size()),
        use_normals_(!o.rest_normals.empty()),
        cos_ok_(double(o.normal_agreement)),
        cap_(double(o.max_distance) / 3),
        bones_(describe_bones(binding, N_, o)),
        samples_(pick_samples(bones_, N_, o)),
        M_(B_),
        prior_R_(B_, Eigen::Matrix3d::Identity()) {
    for (std::size_t b = 0; b < B_; ++b) M_[b] = to_motion(initial[b], binding.bone_pivots[b]);
  }

  void robust_start();
  void fit_bones();
  void fill_weak_bones();
  void refine_jointly();

  std::vector<RigidTransform> transforms() const {
    std::vector<RigidTransform> t(B_);
    for (std::size_t b = 0; b < B_; ++b) t[b] = to_transform(M_[b]);
    return t;
  }
  int iterations() const { return iterations_; }

 private:
  struct Corr {
    V3 x, q, n;
    double d, w;
  };

  V3 rest_at(std::uint32_t v) const { return rest_[v].cast<double>(); }
  // 1 for a unit rest normal, 0 for a zero one (a vertex without triangles: no normal test).
  double rest_normal_norm2(std::uint32_t v) const {
    return double(o_.rest_normals[v].squaredNorm());
  }
  /// Correspondences farther than this are outliers: a multiple of the median distance.
  double outlier_cut(const std::vector<double>& distances) const {
    return std::max(double(o_.outlier_factor) * median(distances), double(o_.min_outlier_distance));
  }
  double start_score(std::size_t b, const Motion& m) const;
  void compute_prior();
  void add_prior(std::size_t b, Step& st) const;
  void build_windows();
  double window_correspondences(std::size_t b);
  void rigid_step(std::size_t b);
  std::vector<std::vector<std::pair<std::uint32_t, double>>> influences() const;
  std::vector<TriangleIndex> joint_hints() const;

  std::span<const Vec3f> rest_;
  const SkinBinding& binding_;
  const SurfaceTarget& target_;
  const FitOptions& o_;
  const std::size_t B_, N_;
  const bool use_normals_;
  const double cos_ok_;
  // Each pass scores the current transforms by the mean distance capped at this, rejected
  // correspondences counting as the cap.
  const double cap_;
  const BoneLayout bones_;
  const Samples samples_;
  std::vector<Motion> M_;
  // The mean rotation of each bone's neighbours (sign-aligned quaternion mean), the target of a
  // pull on the bone's rotation. It fixes what the surface leaves free: the tilt and twist of a
  // short limb segment (tangential sliding), the rotation of a rounded tip.
  std::vector<Eigen::Matrix3d> prior_R_;
  int iterations_ = 0;
  // Per-bone phase: each bone's window of (sample, weight), its last closest triangles, its
  // accepted correspondences this pass and whether it had too few of them.
  std::vector<std::vector<std::pair<std::uint32_t, double>>> window_;
  std::vector<std::vector<TriangleIndex>> hint_;
  std::vector<Corr> corr_;
  std::vector<double> dists_;
  std::vector<char> weak_;
};

void MotionFit::compute_prior() {
  for (std::size_t b = 0; b < B_; ++b) {
    if (bones_.adj[b].empty()) continue;
    std::vector<const Motion*> ms;
    for (std::uint16_t n : bones_.adj[b]) ms.push_back(&M_[n]);
    prior_R_[b] = mean_motion(ms, bones_.pivot[b]).R;
  }
}

/// Adds the pull of bone b's rotation toward prior_R_[b], scaled by the step's own rotational
/// stiffness so that its strength does not depend on the number of rows.
void MotionFit::add_prior(std::size_t b, Step& st) const {
  if (bones_.adj[b].empty() || !(o_.neighbour_weight > 0) || st.rows == 0) return;
  const Eigen::AngleAxisd d(prior_R_[b] * M_[b].R.transpose());
  const V3 phi = d.angle() * d.axis();
  const double lambda = double(o_.neighbour_weight) * st.s_rot;
  st.H.topLeftCorner<3, 3>() += lambda * Eigen::Matrix3d::Identity();
  st.g.head<3>() -= lambda * phi;
}

/// A candidate start's score for bone b: capped distances of up to 16 of its samples, a sample
/// whose moved normal faces away from the surface counting as the cap.
double MotionFit::start_score(std::size_t b, const Motion& m) const {
  constexpr double cap = 0.05;
  const auto& mine = samples_.per_bone[b];
  double sum = 0;
  const std::size_t n = std::min<std::size_t>(mine.size(), 16);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t v = mine[j * mine.size() / n];
    const V3 x = m.apply(rest_at(v));
    const SurfaceHit h = target_.closest(x.cast<float>());
    const bool facing =
        !use_normals_ || (m.R * o_.rest_normals[v].cast<double>()).dot(h.normal.cast<double>()) >=
                             cos_ok_ * rest_normal_norm2(v);
    sum += facing ? std::min(double(h.distance), cap) : cap;
  }
  return sum;
}

/// Phase 0, the robust start. A wrong node match (left/right limbs look alike to SIM) gives a
/// bone a start far from its surface; each bone keeps the best of its own start, its
/// neighbours' mean start and the bones' median translation, scored on a few samples.
void MotionFit::robust_start() {
  if (!o_.robust_start || B_ <= 1) return;
  std::vector<double> tx(B_), ty(B_), tz(B_);
  for (std::size_t b = 0; b < B_; ++b) {
    tx[b] = M_[b].t.x();
    ty[b] = M_[b].t.y();
    tz[b] = M_[b].t.z();
  }
  const V3 med(median(tx), median(ty), median(tz));
  const std::vector<Motion> start = M_;
  for (std::size_t b = 0; b < B_; ++b) {
    if (samples_.per_bone[b].empty()) continue;
    std::vector<Motion> cands{start[b]};
    std::vector<const Motion*> ms;
    for (std::uint16_t n : bones_.adj[b]) ms.push_back(&start[n]);
    if (!ms.empty()) cands.push_back(mean_motion(ms, bones_.pivot[b]));
    Motion g;
    g.c = bones_.pivot[b];
    g.t = med;
    cands.push_back(g);
    double best = start_score(b, cands[0]);
    for (std::size_t c = 1; c < cands.size(); ++c) {
      const double sc = start_score(b, cands[c]);
      if (sc < 0.8 * best) {  // a clear improvement only: keep the given start otherwise
        best = sc;
        M_[b] = cands[c];
      }
    }
  }
}

/// A bone's fitting window: its own samples and every other sample of its neighbours (at half
/// weight). A limb segment alone is a short ring whose tilt the surface barely constrains; with
/// its neighbours it is a piece of limb, and a large motion converges.
void MotionFit::build_windows() {
  window_.assign(B_, {});
  hint_.assign(B_, {});
  for (std::size_t b = 0; b < B_; ++b) {
    for (std::uint32_t v : samples_.per_bone[b]) window_[b].push_back({v, 1.0});
    if (o_.neighbour_window) {
      for (std::uint16_t n : bones_.adj[b]) {
        const auto& theirs = samples_.per_bone[n];
        for (std::size_t j = 0; j < theirs.size(); j += 2) window_[b].push_back({theirs[j], 0.5});
      }
    }
    // Each window sample's last closest triangle: the next pass's query starts from it.
    hint_[b].resize(window_[b].size());
  }
}

/// Bone b's correspondences over its window under its own rigid motion, into corr_ and dists_
/// (too far, or facing away: rejected); returns the window's capped score.
double MotionFit::window_correspondences(std::size_t b) {
  corr_.clear();
  dists_.clear();
  double score = 0;
  for (std::size_t j = 0; j < window_[b].size(); ++j) {
    const auto& [v, w] = window_[b][j];
    const V3 x = M_[b].apply(rest_at(v));
    const SurfaceHit h = target_.closest(x.cast<float>(), hint_[b][j]);
    hint_[b][j] = h.triangle;
    const V3 n = h.normal.cast<double>();
    if ((use_normals_ &&
         (M_[b].R * o_.rest_normals[v].cast<double>()).dot(n) < cos_ok_ * rest_normal_norm2(v)) ||
        !(h.distance <= o_.max_distance)) {
      score += w * cap_;
      continue;
    }
    score += w * std::min(double(h.distance), cap_);
    corr_.push_back({x, h.point.cast<double>(), n, double(h.distance), w});
    dists_.push_back(double(h.distance));
  }
  return score;
}

/// One damped point-to-plane Gauss-Newton step of bone b from corr_, inliers only; a bone with
/// too few inliers to trust a 6-DoF solve is marked weak and left for its neighbours to decide.
void MotionFit::rigid_step(std::size_t b) {
  const double cut = outlier_cut(dists_);
  Step st;
  const V3 c = M_[b].c + M_[b].t;
  for (const Corr& k : corr_) {
    if (k.d > cut) continue;
    st.plane(std::sqrt(k.w), k.x, c, k.n, std::sqrt(k.w) * k.n.dot(k.x - k.q));
  }
  const int need = std::max<int>(
      6, int(std::min<std::size_t>(o_.min_samples_per_bone, samples_.per_bone[b].size() / 2)));
  weak_[b] = st.rows < need ? 1 : 0;
  if (weak_[b]) return;
  V6 d;
  const V3 ax = M_[b].R * bones_.axis[b];
  add_prior(b, st);
  if (st.solve(double(o_.damping), double(o_.twist_damping), ax, d)) apply_step(M_[b], d);
}

/// Phase 1, per-bone rigid ICP, each bone on its own window. Each pass scores the current
/// transforms; a bone whose score got worse goes back to its previous transform and stops. The
/// last pass only scores.
void MotionFit::fit_bones() {
  weak_.assign(B_, 1);
  build_windows();
  std::vector<double> last_score(B_, INFINITY);
  std::vector<Motion> last_motion = M_;
  std::vector<char> done(B_, 0);
  for (int it = 0; it <= o_.bone_iterations && o_.bone_iterations > 0; ++it) {
    ++iterations_;
    compute_prior();
    for (std::size_t b = 0; b < B_; ++b) {
      if (done[b]) continue;
      const double score = window_correspondences(b);
      if (score > last_score[b]) {
        M_[b] = last_motion[b];
        done[b] = 1;
        continue;
      }
      last_score[b] = score;
      last_motion[b] = M_[b];
      if (it == o_.bone_iterations) continue;
      rigid_step(b);
    }
  }
  if (o_.bone_iterations == 0) std::fill(weak_.begin(), weak_.end(), 0);
}

/// Weak bones take their (non-weak) neighbours' mean motion, spreading outward in passes.
void MotionFit::fill_weak_bones() {
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t b = 0; b < B_; ++b) {
      if (!weak_[b]) continue;
      std::vector<const Motion*> ms;
      for (std::uint16_t n : bones_.adj[b]) {
        if (!weak_[n]) ms.push_back(&M_[n]);
      }
      if (ms.empty()) continue;
      M_[b] = mean_motion(ms, bones_.pivot[b]);
      weak_[b] = 0;
      changed = true;
    }
  }
}

/// Per bone, the samples (slots in samples_.all) it moves and its weight in each.
std::vector<std::vector<std::pair<std::uint32_t, double>>> MotionFit::influences() const {
  std::vector<std::vector<std::pair<std::uint32_t, double>>> influenced(B_);
  for (std::size_t i = 0; i < samples_.all.size(); ++i) {
    const std::uint32_t v = samples_.all[i];
    for (int s = 0; s < kMaxBonesPerVertex; ++s) {
      const std::uint16_t w = binding_.weights[v][std::size_t(s)];
      if (w > 0) {
        influenced[binding_.bones[v][std::size_t(s)]].push_back(
            {std::uint32_t(i), double(w) / double(kSkinWeightSum)});
      }
    }
  }
  return influenced;
}

/// Hints for the joint passes: each sample's last triangle in its own bone's window (a bone's
/// own samples open its window).
std::vector<TriangleIndex> MotionFit::joint_hints() const {
  std::vector<TriangleIndex> by_vertex(N_);
  for (std::size_t b = 0; b < B_; ++b) {
    const auto& mine = samples_.per_bone[b];
    for (std::size_t j = 0; j < mine.size(); ++j) by_vertex[mine[j]] = hint_[b][j];
  }
  std::vector<TriangleIndex> hints(samples_.all.size());
  for (std::size_t i = 0; i < samples_.all.size(); ++i) hints[i] = by_vertex[samples_.all[i]];
  return hints;
}

/// Phase 2, joint refinement under the blended skinning (block Gauss-Seidel): each pass finds
/// every sample's correspondence for its blended position, then solves the bones one after the
/// other, each against the blended positions its predecessors' steps have already moved. The
/// same scoring rule as the per-bone passes, for the whole sweep; the last pass only scores.
void MotionFit::refine_jointly() {
  const std::vector<std::uint32_t>& all = samples_.all;
  const auto influenced = influences();
  std::vector<V3> xs(all.size()), qs(all.size()), ns(all.size());
  std::vector<char> ok(all.size());
  std::vector<TriangleIndex> joint_hint = joint_hints();
  double joint_score = INFINITY;
  std::vector<Motion> joint_motion = M_;
  for (int it = 0; it <= o_.joint_iterations && o_.joint_iterations > 0 && !all.empty(); ++it) {
    ++iterations_;
    // Correspondences of the blended sample positions.
    dists_.clear();
    double score = 0;
    std::vector<double> dd(all.size());
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::uint32_t v = all[i];
      V3 p = V3::Zero();
      for (int s = 0; s < kMaxBonesPerVertex; ++s) {
        const std::uint16_t w = binding_.weights[v][std::size_t(s)];
        if (w > 0) {
          p += (double(w) / double(kSkinWeightSum)) *
               M_[binding_.bones[v][std::size_t(s)]].apply(rest_at(v));
        }
      }
      xs[i] = p;
      const SurfaceHit h = target_.closest(p.cast<float>(), joint_hint[i]);
      joint_hint[i] = h.triangle;
      qs[i] = h.point.cast<double>();
      ns[i] = h.normal.cast<double>();
      dd[i] = double(h.distance);
      ok[i] = h.distance <= o_.max_distance &&
              (!use_normals_ ||
               (M_[bones_.dominant[v]].R * o_.rest_normals[v].cast<double>()).dot(ns[i]) >=
                   cos_ok_ * rest_normal_norm2(v));
      if (ok[i]) dists_.push_back(dd[i]);
      score += ok[i] ? std::min(dd[i], cap_) : cap_;
    }
    if (score > joint_score) {
      M_ = joint_motion;
      break;
    }
    joint_score = score;
    joint_motion = M_;
    if (it == o_.joint_iterations) break;
    // One Gauss-Seidel sweep over the bones, inliers only.
    const double cut = outlier_cut(dists_);
    for (std::size_t i = 0; i < all.size(); ++i) ok[i] = ok[i] && dd[i] <= cut;
    compute_prior();
    for (std::size_t b = 0; b < B_; ++b) {
      Step st;
      const V3 c = M_[b].c + M_[b].t;
      for (const auto& [i, w] : influenced[b]) {
        if (!ok[i]) continue;
        const V3 xb = M_[b].apply(rest_at(all[i]));
        st.plane(w, xb, c, ns[i], ns[i].dot(xs[i] - qs[i]));
      }
      add_prior(b, st);
      V6 d;
      if (!st.solve(double(o_.damping), double(o_.twist_damping), M_[b].R * bones_.axis[b], d))
        continue;
      const Motion old = M_[b];
      apply_step(M_[b], d);
      for (const auto& [i, w] : influenced[b]) {
        const V3 p = rest_at(all[i]);
        xs[i] += w * (M_[b].apply(p) - old.apply(p));
      }
    }
  }
}

/// The fitted transforms measured on the decoder's path against the start's; never worse
/// than the start (the start itself is returned then).
FrameFit measure_against_start(std::span<const Vec3f> rest, const SkinBinding& binding,
                               const SurfaceTarget& target, std::span<const RigidTransform> initial,
                               const FitOptions& o, FrameFit fit) {
  const std::vector<std::uint32_t> eval = error_vertices(rest.size(), o);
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

}  // namespace

Result<FrameFit> fit_node_transforms(std::span<const Vec3f> rest, const SkinBinding& binding,
                                     const SurfaceTarget& target,
                                     std::span<const RigidTransform> initial, const FitOptions& o) {
  T3DV_RETURN_IF_ERROR(check_fit_arguments(rest, binding, initial, o));
  MotionFit motions(rest, binding, target, initial, o);
  motions.robust_start();
  motions.fit_bones();
  motions.fill_weak_bones();
  motions.refine_jointly();
  FrameFit fit;
  fit.iterations = motions.iterations();
  fit.transforms = motions.transforms();
  return measure_against_start(rest, binding, target, initial, o, std::move(fit));
}

}  // namespace t3dv
