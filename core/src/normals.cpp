// normals.cpp — PCA normals of k-nearest-neighbour patches.
#include "slicegrasp/normals.hpp"

#include <Eigen/Eigenvalues>

#include "scatter.hpp"

namespace slicegrasp {

Status estimate_normal_at(const OctreeBase& tree, const Vec3& q, std::uint32_t k, Vec3* normal,
                          Real* curvature) noexcept {
  if (k < 3 || k > kMaxKnn || normal == nullptr) return Status::kInvalidArgument;
  if (!tree.built()) return Status::kEmptyInput;
  PointIndex idx[kMaxKnn];
  std::size_t n = 0;
  const Status s = tree.knn(q, Span<PointIndex>(idx, k), Span<Real>(), &n);
  if (!ok(s)) return s;
  if (n < 3) return Status::kDegenerate;
  const PointSet& pts = tree.points();
  Vec3 mean;
  Mat3 cov;
  detail::mean_and_scatter(n, [&](std::size_t i) { return pts.point(idx[i]); }, Vec3::Zero(), &mean,
                           &cov);
  const Real trace = cov.trace();
  if (!(trace > Real(0))) return Status::kDegenerate;
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  if (es.info() != Eigen::Success) return Status::kDegenerate;
  // Eigenvalues ascending: column 0 is the normal. Need a surface, not a line:
  // the middle eigenvalue must be clearly positive.
  if (!(es.eigenvalues()(1) > trace * Real(1e-12))) return Status::kDegenerate;
  *normal = es.eigenvectors().col(0).normalized();
  if (curvature != nullptr) *curvature = es.eigenvalues()(0) / trace;
  return Status::kOk;
}

Status estimate_normals(const OctreeBase& tree, const NormalParams& params, Span<Real> out,
                        std::size_t* degenerate) noexcept {
  if (degenerate != nullptr) *degenerate = 0;
  if (!tree.built()) return Status::kEmptyInput;
  if (params.k < 3 || params.k > kMaxKnn || !params.reference.allFinite() ||
      (params.orientation != NormalOrientation::kAwayFromCentroid &&
       params.orientation != NormalOrientation::kTowardViewpoint)) {
    return Status::kInvalidArgument;
  }
  const PointSet& pts = tree.points();
  if (out.size < 3 * pts.count) return Status::kCapacityExceeded;
  std::size_t bad = 0;
  // The points are taken in the tree's slot (Morton) order, so consecutive
  // queries read the same nodes and neighbours from cache; each normal is
  // the same as in any other order (100k-point sphere: 1.37x faster than in
  // input order; 1M: 2.4x).
  for (std::size_t s = 0; s < pts.count; ++s) {
    const std::size_t i = tree.slot(static_cast<PointIndex>(s));
    const Vec3 p = pts.point(i);
    const Vec3 dir = params.orientation == NormalOrientation::kAwayFromCentroid
                         ? Vec3(p - params.reference)
                         : Vec3(params.reference - p);
    Vec3 n;
    if (!ok(estimate_normal_at(tree, p, params.k, &n))) {
      ++bad;
      // unit_direction(): |dir| of a reference near 1e154 (double) or 1e19
      // (float) overflowed and gave a zero normal.
      n = has_direction(dir) ? unit_direction(dir) : Vec3(Vec3::UnitZ());
    } else if (n.dot(dir) < Real(0)) {
      n = -n;
    }
    out[3 * i + 0] = n.x();
    out[3 * i + 1] = n.y();
    out[3 * i + 2] = n.z();
  }
  if (degenerate != nullptr) *degenerate = bad;
  return Status::kOk;
}

}  // namespace slicegrasp
