// slicegrasp/normals.hpp — surface normals for point clouds that have none.
//
// Why it exists: depth-sensor clouds come without normals, and the wrench of a
// contact needs one. The normal at a point is the eigenvector of the smallest
// eigenvalue of the covariance of its k nearest neighbours (found with the
// octree), oriented by a rule the caller picks.
//
// Allocation-free: fixed 3x3 Eigen solver, neighbours in a stack buffer of
// kMaxKnn entries.
#pragma once

#include "slicegrasp/octree.hpp"

namespace slicegrasp {

enum class NormalOrientation : std::uint8_t {
  kAwayFromCentroid = 0,  ///< n.(p - centroid) >= 0: right for convex, closed objects
  kTowardViewpoint = 1,   ///< n.(viewpoint - p) >= 0: right for single-view depth clouds
};

struct NormalParams {
  std::uint32_t k = 12;  ///< neighbours including the point itself; 3..kMaxKnn
  NormalOrientation orientation = NormalOrientation::kAwayFromCentroid;
  Vec3 reference = Vec3::Zero();  ///< the centroid or the viewpoint, object frame, m
};

/// Unoriented unit normal at q from its k nearest neighbours in `tree`; also the
/// surface variation l3 / (l1 + l2 + l3) in *curvature when not null.
/// Errors: kInvalidArgument (k outside 3..kMaxKnn), kEmptyInput (tree empty),
/// kDegenerate (fewer than 3 neighbours, or they are all one point).
Status estimate_normal_at(const OctreeBase& tree, const Vec3& q, std::uint32_t k, Vec3* normal,
                          Real* curvature = nullptr) noexcept;

/// Normals of every point of the tree's PointSet, oriented by `params`, written
/// to out[3*i + 0..2]. Precondition: out.size >= 3 * points.count, else
/// kCapacityExceeded (nothing written). A point whose neighbourhood is
/// degenerate gets the orientation direction itself (unit, however far the
/// reference; +z when it is zero or its difference overflowed) and is counted
/// in *degenerate when not null. O(n k log n). The points are visited in the
/// tree's slot order (spatially coherent queries); each result depends only on
/// its point. Errors: kInvalidArgument (k outside
/// 3..kMaxKnn, a non-finite reference, an orientation that is no
/// NormalOrientation value), kEmptyInput (tree not built).
Status estimate_normals(const OctreeBase& tree, const NormalParams& params, Span<Real> out,
                        std::size_t* degenerate = nullptr) noexcept;

}  // namespace slicegrasp
