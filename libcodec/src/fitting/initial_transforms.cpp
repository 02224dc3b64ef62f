// initial_transforms: node transforms from SIM's matched node pairs (centroid offsets, optional
// principal-axis swing), propagated to unmatched nodes over the finest-level Reeb edges.
#include <algorithm>
#include <cmath>
#include <deque>

#include "geometry.h"
#include "t3dv/fitting.h"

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
  std::vector<char> matched(bones, 0);
  for (const SimPair& p : pairs) {
    if (!p.a.valid() || !p.b.valid()) continue;
    if (p.a.value() < kfirst || p.a.value() >= kfirst + bones) continue;
    if (p.b.value() < ffirst || p.b.value() >= ffirst + fcount) continue;
    const std::size_t b = p.a.value() - kfirst;
    if (matched[b]) continue;
    matched[b] = 1;
    const ReebNode& na = key.node(p.a);
    const ReebNode& nb = frame.node(p.b);
    RigidTransform t;
    t.translation = nb.centroid - na.centroid;
    if (options.use_axes && na.axis_sigma[0] >= options.elongation * na.axis_sigma[1] &&
        nb.axis_sigma[0] >= options.elongation * nb.axis_sigma[1]) {
      const Eigen::Quaterniond q =
          swing(na.axes[0].cast<double>().normalized(), nb.axes[0].cast<double>().normalized());
      t.rotation = normalized(Quat{float(q.w()), float(q.x()), float(q.y()), float(q.z())});
    }
    out[b] = t;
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
    // Not reached (a component without any match): its component's centroid offset.
    RigidTransform t;
    if (!frame.components.empty() && nb.component < key.components.size()) {
      const std::size_t fc = nb.component < frame.components.size() ? nb.component : 0;
      t.translation = frame.components[fc].centroid - key.components[nb.component].centroid;
    }
    out[b] = t;
  }
  return out;
}

}  // namespace t3dv
