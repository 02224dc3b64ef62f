// Internal: not installed, may change in any commit (docs/architecture.md "Public API and
// internals"); used by the library, tools/, tests/, bench/ and fuzz/ of this repository.
//
// The dictionary's view of a capture's shapes (dictionary.h's ShapeOracle) over aMRGs: SIM as
// the dissimilarity and its proven lower bound (topology.h) for exact pruning of the leader rule.
// Header-only, so that the dictionary module itself does not depend on the topology module.
#pragma once

#include <vector>

#include "t3dv/dictionary.h"
#include "t3dv/internal/topology.h"

namespace t3dv {

class ReebOracle : public ShapeOracle {
 public:
  /// `graphs` (one per frame, in frame order) must outlive the oracle.
  explicit ReebOracle(std::vector<const ReebGraph*> graphs) : graphs_(std::move(graphs)) {}
  std::uint32_t frame_count() const override { return std::uint32_t(graphs_.size()); }
  double dissimilarity(FrameIndex a, FrameIndex b) const override {
    return a == b ? 0.0 : reeb_dissimilarity(*graphs_[a.value()], *graphs_[b.value()]);
  }
  double lower_bound(FrameIndex a, FrameIndex b) const override {
    return a == b ? 0.0 : reeb_dissimilarity_lower_bound(*graphs_[a.value()], *graphs_[b.value()]);
  }

 private:
  std::vector<const ReebGraph*> graphs_;
};

}  // namespace t3dv
