// A nanoflann kd-tree over a span of float points (internal to the fitting module).
#pragma once

#include <memory>
#include <nanoflann.hpp>
#include <span>

#include "t3dv/mesh.h"

namespace t3dv::fitting_detail {

class PointTree {
 public:
  /// `points` must outlive the tree.
  explicit PointTree(std::span<const Vec3f> points) : cloud_{points} {
    tree_ = std::make_unique<Tree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_->buildIndex();
  }
  /// Index of the nearest point (the tree is non-empty).
  std::uint32_t nearest(const Vec3f& p) const {
    std::uint32_t i = 0;
    float d2 = 0;
    tree_->knnSearch(p.data(), 1, &i, &d2);
    return i;
  }

 private:
  struct Cloud {
    std::span<const Vec3f> pts;
    std::size_t kdtree_get_point_count() const { return pts.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
    template <class B>
    bool kdtree_get_bbox(B&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>,
                                                   Cloud, 3, std::uint32_t>;
  Cloud cloud_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace t3dv::fitting_detail
