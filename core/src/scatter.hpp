// scatter.hpp (internal to core/src) — the mean and scatter matrix of a point set.
//
// Why it exists: the object's principal frame (pca.cpp), a k-NN patch's
// normal (normals.cpp) and an octree node's frame (octree.cpp) all start from
// the same two passes over their points; each reads its points differently,
// through `point(i)`.
#pragma once

#include <cstddef>

#include "slicegrasp/types.hpp"

namespace slicegrasp {
namespace detail {

/// For the n >= 1 points point(0..n-1) (object frame, m), relative to
/// `origin` (a point near them keeps the sums small; zero is exact):
/// *mean = their mean minus origin, *scatter = sum of (p - origin - mean)
/// (p - origin - mean)^T (the covariance times n). Two passes, no heap.
template <typename Point>
void mean_and_scatter(std::size_t n, Point&& point, const Vec3& origin, Vec3* mean,
                      Mat3* scatter) noexcept {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) m += point(i) - origin;
  m /= static_cast<Real>(n);
  Mat3 c = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = point(i) - origin - m;
    c.noalias() += d * d.transpose();
  }
  *mean = m;
  *scatter = c;
}

}  // namespace detail
}  // namespace slicegrasp
