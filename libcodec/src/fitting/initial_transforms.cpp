// initial_transforms: node transforms from SIM's matched node pairs (centroid offsets, optional
// principal-axis swing), propagated to unmatched nodes over the finest-level Reeb edges.
#include <algorithm>
#include <cmath>
#include <deque>

#include <Eigen/SVD>

#include "geometry.h"
#include "t3dv/internal/fitting.h"

namespace t3dv {

using fitting_detail::Motion;
using fitting_detail::repivot;
using fitting_detail::to_motion;
using fitting_detail::to_transform;

namespace {

/// The smallest rotation taking unit a to unit b, with b's sign chosen to make it ≤ 90°.
Eigen::Quaterniond swing(Eigen::Vector3d a, Eigen::Vector3d b) {
  if (a.dot(b) < 0) b = -b;
  return Eigen::Quaterniond::FromTwoVectors(a, b);
}

/// A rigid motion of a whole component from matched node centroids: Kabsch on the pairs,
/// trimmed three times (residual ≤ max(2.5 × median, floor)); translation only with fewer than
/// six pairs, the centroid offset with fewer than three.
struct PairPoint {
  Eigen::Vector3d a, b;
  double w;
};

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

Motion component_motion(const std::vector<PairPoint>& pts, const Eigen::Vector3d& ca,
                        const Eigen::Vector3d& cb, double floor) {
  Motion m;
  m.c = ca;
  m.t = cb - ca;
  if (pts.size() < 3) return m;
  // Start from the per-axis median displacement (robust to a minority of wrong pairs), then
  // alternate trimming and a fit on the kept pairs: Kabsch with six or more, else translation.
  std::vector<double> dx, dy, dz;
  for (const PairPoint& p : pts) {
    dx.push_back(p.b.x() - p.a.x());
    dy.push_back(p.b.y() - p.a.y());
    dz.push_back(p.b.z() - p.a.z());
  }
  m.t = Eigen::Vector3d(median_of(dx), median_of(dy), median_of(dz));
  for (int round = 0; round < 3; ++round) {
    std::vector<double> res;
    for (const PairPoint& p : pts) res.push_back((m.apply(p.a) - p.b).norm());
    const double cut = std::max(2.5 * median_of(res), floor);
    double wsum = 0;
    Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (res[i] > cut) continue;
      wsum += pts[i].w;
      ma += pts[i].w * pts[i].a;
      mb += pts[i].w * pts[i].b;
      ++kept;
    }
    if (kept < 3 || !(wsum > 0)) break;
    ma /= wsum;
    mb /= wsum;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (kept >= 6) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (res[i] <= cut) H += pts[i].w * (pts[i].a - ma) * (pts[i].b - mb).transpose();
      }
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
      R = svd.matrixV() * D * svd.matrixU().transpose();
    }
    m.R = R;
    m.c = ma;
    m.t = mb - ma;
  }
  return m;
}

}  // namespace

std::vector<RigidTransform> initial_transforms(const ReebGraph& key, const ReebGraph& frame,
                                               std::span<const SimPair> pairs,
                                               const InitialTransformOptions& options) {
  const int rk = key.levels, rf = frame.levels;
  const std::uint32_t kfirst = key.level_offset[std::size_t(rk)];
  const std::size_t bones = key.node_count(rk);
  const std::uint32_t ffirst = frame.level_offset[std::size_t(rf)];
  const std::size_t fcount = frame.node_count(rf);
  std::vector<RigidTransform> out(bones);
  std::vector<int> match(bones, -1);  // frame node (global id) of each bone's first pair
  for (const SimPair& p : pairs) {
    if (!p.a.valid() || !p.b.valid()) continue;
    if (p.a.value() < kfirst || p.a.value() >= kfirst + bones) continue;
    if (p.b.value() < ffirst || p.b.value() >= ffirst + fcount) continue;
    const std::size_t b = p.a.value() - kfirst;
    if (match[b] < 0) match[b] = int(p.b.value());
  }
  // Each key component's rigid motion from its pairs; a pair that this motion does not carry
  // near its match (left and right limbs look alike to SIM) is dropped.
  const std::size_t ncomp = key.components.size();
  std::vector<Motion> comp(ncomp);
  std::vector<double> radius(ncomp, 0);
  for (std::size_t c = 0; c < ncomp; ++c) {
    std::vector<PairPoint> pts;
    for (std::size_t b = 0; b < bones; ++b) {
      const ReebNode& na = key.nodes[kfirst + b];
      if (match[b] < 0 || na.component != c) continue;
      pts.push_back({na.centroid.cast<double>(),
                     frame.nodes[std::size_t(match[b])].centroid.cast<double>(),
                     double(std::max(na.area, 1e-6f))});
    }
    const double size = std::sqrt(std::max(key.kept_area * double(key.components[c].area), 1e-12));
    radius[c] = double(options.match_radius) * size;
    const Eigen::Vector3d ca = key.components[c].centroid.cast<double>();
    const Eigen::Vector3d cb =
        frame.components.empty()
            ? ca
            : frame.components[c < frame.components.size() ? c : 0].centroid.cast<double>();
    comp[c] = component_motion(pts, ca, cb, 0.02 * size);
  }
  std::vector<char> matched(bones, 0);
  for (std::size_t b = 0; b < bones; ++b) {
    if (match[b] < 0) continue;
    const ReebNode& na = key.nodes[kfirst + b];
    const ReebNode& nb = frame.nodes[std::size_t(match[b])];
    if (na.component >= ncomp) continue;
    const Motion& g = comp[na.component];
    if ((g.apply(na.centroid.cast<double>()) - nb.centroid.cast<double>()).norm() >
        radius[na.component]) {
      continue;
    }
    matched[b] = 1;
    Motion m = repivot(g, na.centroid.cast<double>());
    m.t = (nb.centroid - na.centroid).cast<double>();
    if (options.use_axes && na.axis_sigma[0] >= options.elongation * na.axis_sigma[1] &&
        nb.axis_sigma[0] >= options.elongation * nb.axis_sigma[1]) {
      const Eigen::Quaterniond q =
          swing(na.axes[0].cast<double>().normalized(), nb.axes[0].cast<double>().normalized());
      m.R = q.toRotationMatrix();
    }
    out[b] = to_transform(m);
  }
  // Multi-source BFS from the matched bones in ascending order: each unmatched bone takes the
  // rigid motion (re-expressed about its own pivot) of the bone that reached it first.
  const BoneAdjacency adj = bone_adjacency(key);
  std::vector<int> from(bones, -1);
  std::deque<std::size_t> queue;
  for (std::size_t b = 0; b < bones; ++b) {
    if (matched[b]) {
      from[b] = int(b);
      queue.push_back(b);
    }
  }
  while (!queue.empty()) {
    const std::size_t b = queue.front();
    queue.pop_front();
    for (std::uint16_t n : adj[b]) {
      if (from[n] >= 0) continue;
      from[n] = from[b];
      queue.push_back(n);
    }
  }
  for (std::size_t b = 0; b < bones; ++b) {
    const ReebNode& nb = key.nodes[kfirst + b];
    if (matched[b]) continue;
    if (from[b] >= 0) {
      const std::size_t s = std::size_t(from[b]);
      const Motion m = to_motion(out[s], key.nodes[kfirst + s].centroid);
      out[b] = to_transform(repivot(m, nb.centroid.cast<double>()));
      continue;
    }
    // Not reached (a component without an accepted match): the component's motion.
    if (nb.component < ncomp) {
      out[b] = to_transform(repivot(comp[nb.component], nb.centroid.cast<double>()));
    }
  }
  return out;
}

}  // namespace t3dv
