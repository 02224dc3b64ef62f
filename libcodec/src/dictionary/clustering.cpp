// The leader rule (Eq. 3–4 read as an algorithm; spec/dictionary.md "Classes").
//
// Why creation order is also the fastest exact order: frame t must join the *earliest* class
// whose leader matches. Whatever order we test leaders in, proving that class k is the answer
// requires ruling out every class j < k, and with nothing but the oracle's contract (no triangle
// inequality) the only proof that j does not match is lower_bound(j, t) >= tau or a
// dissimilarity call. Testing the previous frame's class first therefore never saves a call:
// if it matches, every earlier class with lower_bound < tau must still be evaluated; if an
// earlier class matches, the early call was wasted. Scanning in creation order and stopping at
// the first match evaluates exactly the unavoidable set {j <= k : lower_bound(j, t) < tau}.
#include <vector>

#include "oracle_check.h"
#include "t3dv/dictionary.h"

namespace t3dv {
namespace {

Result<Clustering> leader_rule(const ShapeOracle& oracle, double tau, bool use_lb) {
  if (!detail::valid_tau(tau)) return detail::bad_tau(tau);
  const std::uint32_t n = oracle.frame_count();
  if (n == 0) return invalid_argument("cannot learn a dictionary from an empty sequence");
  Clustering c;
  c.frame_class.resize(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const FrameIndex ft(t);
    ClusterIndex found = ClusterIndex::invalid();
    for (std::uint32_t k = 0; k < c.class_count(); ++k) {
      const FrameIndex leader = c.leaders[k];
      if (use_lb) {
        ++c.stats.lower_bound_calls;
        if (oracle.lower_bound(leader, ft) >= tau) {
          ++c.stats.pruned;
          continue;
        }
      }
      ++c.stats.sim_calls;
      const double d = oracle.dissimilarity(leader, ft);
      if (!detail::valid_dissimilarity(d)) return detail::bad_dissimilarity(d, leader, ft);
      if (d < tau) {
        found = ClusterIndex(k);
        break;
      }
    }
    if (!found.valid()) {
      found = ClusterIndex(c.class_count());
      c.leaders.push_back(ft);
    }
    c.frame_class[t] = found;
  }
  return c;
}

}  // namespace

Result<Clustering> cluster_leader_rule(const ShapeOracle& oracle,
                                       const ClusteringOptions& options) {
  return leader_rule(oracle, options.tau, options.use_lower_bound);
}

Result<Clustering> cluster_leader_rule_exhaustive(const ShapeOracle& oracle, double tau) {
  return leader_rule(oracle, tau, false);
}

}  // namespace t3dv
