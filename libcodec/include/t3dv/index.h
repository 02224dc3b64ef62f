// Typed indices: a FrameIndex cannot be passed where a NodeIndex is expected.
//
// Public API (installed with t3dv::decoder and t3dv::codec; stable within a major version,
// docs/architecture.md "Public API and internals"). Header-only value types: no shared state,
// usable from any thread.
#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <limits>

namespace t3dv {

/// A 32-bit index tagged with what it indexes. Explicit construction, explicit `.value()`.
template <typename Tag>
class StrongIndex {
 public:
  using value_type = std::uint32_t;
  constexpr StrongIndex() = default;
  constexpr explicit StrongIndex(value_type v) : v_(v) {}
  constexpr value_type value() const { return v_; }
  constexpr bool valid() const { return v_ != kInvalid; }
  static constexpr StrongIndex invalid() { return StrongIndex(kInvalid); }
  constexpr StrongIndex& operator++() {
    ++v_;
    return *this;
  }
  constexpr StrongIndex operator+(value_type d) const { return StrongIndex(v_ + d); }
  constexpr auto operator<=>(const StrongIndex&) const = default;

 private:
  static constexpr value_type kInvalid = std::numeric_limits<value_type>::max();
  value_type v_ = kInvalid;
};

using FrameIndex = StrongIndex<struct FrameTag>;        ///< a frame of a capture or file
using VertexIndex = StrongIndex<struct VertexTag>;      ///< a vertex of one mesh
using TriangleIndex = StrongIndex<struct TriangleTag>;  ///< a triangle of one mesh
using NodeIndex = StrongIndex<struct NodeTag>;          ///< a Reeb-graph node of one frame
using ClusterIndex = StrongIndex<struct ClusterTag>;    ///< a topology class of a dictionary
using KeyframeIndex = StrongIndex<struct KeyframeTag>;  ///< a keyframe of a .t3dv file
using MaterialIndex = StrongIndex<struct MaterialTag>;  ///< a material of one mesh

}  // namespace t3dv

template <typename Tag>
struct std::hash<t3dv::StrongIndex<Tag>> {
  std::size_t operator()(t3dv::StrongIndex<Tag> i) const noexcept {
    return std::hash<std::uint32_t>()(i.value());
  }
};
