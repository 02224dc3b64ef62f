// Structural checks of a Reeb graph, so SIM and the codec can index it without further checks.
#include <cmath>

#include "t3dv/internal/topology.h"

namespace t3dv {

Status validate_reeb_graph(const ReebGraph& g) {
  const int R = g.levels;
  if (R < kMinReebLevels || R > kMaxReebLevels) {
    return corrupt("Reeb graph: levels " + std::to_string(R) + " out of range");
  }
  const auto levels = std::size_t(R) + 2;
  if (g.level_offset.size() != levels || g.edge_level_offset.size() != levels) {
    return corrupt("Reeb graph: level offset tables have the wrong size");
  }
  if (g.level_offset[0] != 0 || g.level_offset.back() != g.nodes.size() ||
      g.edge_level_offset[0] != 0 || g.edge_level_offset.back() != g.edges.size()) {
    return corrupt("Reeb graph: level offsets do not cover the nodes / edges");
  }
  for (std::size_t r = 0; r + 1 < levels; ++r) {
    if (g.level_offset[r] > g.level_offset[r + 1] ||
        g.edge_level_offset[r] > g.edge_level_offset[r + 1]) {
      return corrupt("Reeb graph: level offsets decrease at level " + std::to_string(r));
    }
  }
  if (g.level_offset[1] != g.components.size()) {
    return corrupt("Reeb graph: level 0 must hold exactly one node per component");
  }
  for (std::size_t c = 0; c < g.components.size(); ++c) {
    const ReebComponent& comp = g.components[c];
    if (comp.root.value() != c || !std::isfinite(comp.area) || !comp.centroid.allFinite()) {
      return corrupt("Reeb graph: component " + std::to_string(c) + " is inconsistent");
    }
  }
  for (int r = 0; r <= R; ++r) {
    for (std::uint32_t i = g.level_offset[std::size_t(r)]; i < g.level_offset[std::size_t(r) + 1];
         ++i) {
      const ReebNode& n = g.nodes[i];
      const std::string where = "Reeb graph: node " + std::to_string(i) + ": ";
      if (n.level != r || n.interval >= (1u << r) || n.component >= g.components.size()) {
        return corrupt(where + "level, interval or component out of range");
      }
      if (!(std::isfinite(n.area) && n.area >= 0 && n.area <= 1.0001f && std::isfinite(n.length) &&
            n.length >= 0 && n.length <= 1.0001f && std::isfinite(n.cord) && n.cord >= 0 &&
            std::isfinite(n.mu_min) && std::isfinite(n.mu_max) && n.mu_min <= n.mu_max &&
            n.centroid.allFinite() && n.axis_sigma.allFinite() && n.axes[0].allFinite() &&
            n.axes[1].allFinite() && n.axes[2].allFinite() && std::isfinite(n.axial) &&
            n.axial >= 0 && std::isfinite(n.radial) && n.radial >= 0)) {
        return corrupt(where + "attribute not finite or out of range");
      }
      if (r == 0) {
        if (n.parent.valid()) return corrupt(where + "a level-0 node has a parent");
      } else {
        const std::uint32_t p = n.parent.value();
        if (!n.parent.valid() || p < g.level_offset[std::size_t(r) - 1] ||
            p >= g.level_offset[std::size_t(r)]) {
          return corrupt(where + "parent not on the previous level");
        }
        const ReebNode& pn = g.nodes[p];
        if (i < pn.first_child || i - pn.first_child >= pn.child_count ||
            pn.component != n.component || n.interval / 2 != pn.interval) {
          return corrupt(where + "not among its parent's children");
        }
      }
      if (n.child_count > 0) {
        if (r == R) return corrupt(where + "a finest-level node has children");
        const std::uint64_t end = std::uint64_t(n.first_child) + n.child_count;
        if (n.first_child < g.level_offset[std::size_t(r) + 1] ||
            end > g.level_offset[std::size_t(r) + 2]) {
          return corrupt(where + "children outside the next level");
        }
        for (std::uint32_t c = n.first_child; c < end; ++c) {
          if (g.nodes[c].parent.value() != i) return corrupt(where + "child with another parent");
        }
      }
    }
    for (std::uint32_t e = g.edge_level_offset[std::size_t(r)];
         e < g.edge_level_offset[std::size_t(r) + 1]; ++e) {
      const ReebEdge& edge = g.edges[e];
      if (!(edge.a < edge.b) || edge.a.value() < g.level_offset[std::size_t(r)] ||
          edge.b.value() >= g.level_offset[std::size_t(r) + 1]) {
        return corrupt("Reeb graph: edge " + std::to_string(e) + " not within its level");
      }
    }
  }
  // Every finest node must be someone's child (levels > 0), checked via child counts summing.
  std::uint64_t children = 0;
  for (std::uint32_t i = 0; i < g.level_offset[std::size_t(R)]; ++i)
    children += g.nodes[i].child_count;
  if (children != g.nodes.size() - g.components.size()) {
    return corrupt("Reeb graph: child counts do not cover the nodes");
  }
  if (g.vertex_mu.size() != g.vertex_node.size()) {
    return corrupt("Reeb graph: vertex tables differ in size");
  }
  const std::uint32_t finest_lo = g.level_offset[std::size_t(R)];
  const std::uint32_t finest_hi = g.level_offset[std::size_t(R) + 1];
  for (std::size_t v = 0; v < g.vertex_node.size(); ++v) {
    const NodeIndex n = g.vertex_node[v];
    if (n.valid() && (n.value() < finest_lo || n.value() >= finest_hi)) {
      return corrupt("Reeb graph: vertex " + std::to_string(v) + " maps to a non-finest node");
    }
  }
  return {};
}

}  // namespace t3dv
