// pca.cpp — covariance, 3x3 eigen decomposition, extents and classification.
#include "slicegrasp/pca.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "scatter.hpp"

namespace slicegrasp {
namespace {

Vec3 canonical_sign(const Vec3& v) noexcept {
  Eigen::Index i = 0;
  v.cwiseAbs().maxCoeff(&i);
  return v(i) < Real(0) ? Vec3(-v) : v;
}

}  // namespace

const char* to_string(ObjectClass c) noexcept {
  switch (c) {
    case ObjectClass::k1D: return "1-D";
    case ObjectClass::k2D: return "2-D";
    case ObjectClass::k3DLarge: return "3-D large";
    case ObjectClass::k3DSmall: return "3-D small";
  }
  return "unknown";
}

void measure_about(const PointSet& points, const Vec3& centre, ObjectFrame* f) noexcept {
  f->centroid = centre;
  f->extent_lo = Vec3::Constant(std::numeric_limits<Real>::max());
  f->extent_hi = Vec3::Constant(std::numeric_limits<Real>::lowest());
  Real rho2 = 0, r1 = 0, r3 = 0;
  for (std::size_t i = 0; i < points.count; ++i) {
    const Vec3 d = points.point(i) - centre;
    const Vec3 q = f->axes.transpose() * d;
    f->extent_lo = f->extent_lo.cwiseMin(q);
    f->extent_hi = f->extent_hi.cwiseMax(q);
    rho2 = std::max(rho2, q.squaredNorm());
    r1 = std::max(r1, q.y() * q.y() + q.z() * q.z());
    r3 = std::max(r3, q.x() * q.x() + q.y() * q.y());
  }
  f->rho = std::sqrt(rho2);
  f->radius_about_e1 = std::sqrt(r1);
  f->radius_about_e3 = std::sqrt(r3);
}

Status analyse_object(const PointSet& points, const GripperModel& gripper,
                      const ClassifierParams& params, ObjectFrame* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  const Status v = points.validate();
  if (!ok(v)) return v;
  if (!(params.elongation_ratio > Real(1)) || !(params.flatness_ratio > Real(1)) ||
      !(params.small_extent_ratio > Real(0)) || !std::isfinite(params.elongation_ratio) ||
      !std::isfinite(params.flatness_ratio) || !std::isfinite(params.small_extent_ratio)) {
    return Status::kInvalidArgument;
  }
  if (!ok(gripper.validate())) return Status::kInvalidArgument;
  const std::size_t n = points.count;
  if (n == 0) return Status::kEmptyInput;

  Real scale = 0;  // the largest |coordinate|: what rounding of the points is relative to
  bool all_same = true;  // exactly: the mean's rounding grows with n, so the spread test alone misses copies
  const Vec3 p0 = points.point(0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = points.point(i);
    if (!p.allFinite()) return Status::kInvalidArgument;
    scale = std::max(scale, p.cwiseAbs().maxCoeff());
    all_same = all_same && p == p0;
    if (points.has_normals()) {
      const Vec3 nv = points.normal(i);
      if (!has_direction(nv)) return Status::kInvalidArgument;
    }
  }
  Vec3 mean;
  Mat3 cov;
  detail::mean_and_scatter(n, [&](std::size_t i) { return points.point(i); }, Vec3::Zero(), &mean,
                           &cov);
  cov /= static_cast<Real>(n);
  // Coordinates whose squares overflow have no covariance to classify.
  if (!cov.allFinite() || !mean.allFinite()) return Status::kInvalidArgument;
  // Identical points give a spread of rounding noise only (about (eps |x|)^2), not 0.
  const Real noise = Real(64) * std::numeric_limits<Real>::epsilon() * scale;
  if (all_same || !(cov.trace() > noise * noise)) return Status::kDegenerate;

  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  if (es.info() != Eigen::Success) return Status::kDegenerate;
  ObjectFrame f;
  f.centroid = mean;
  f.num_points = n;
  // Eigen sorts ascending.
  for (int i = 0; i < 3; ++i) f.eigenvalues(i) = std::max(Real(0), es.eigenvalues()(2 - i));
  const Vec3 e1 = canonical_sign(es.eigenvectors().col(2));
  const Vec3 e2 = canonical_sign(es.eigenvectors().col(1));
  f.axes.col(0) = e1;
  f.axes.col(1) = e2;
  f.axes.col(2) = e1.cross(e2).normalized();
  measure_about(points, mean, &f);

  const Real l1 = f.eigenvalues(0), l2 = f.eigenvalues(1), l3 = f.eigenvalues(2);
  const Real inf = std::numeric_limits<Real>::infinity();
  const Real tiny = l1 * std::numeric_limits<Real>::epsilon() * Real(16);
  const Real elongation = l2 > tiny ? l1 / l2 : inf;
  const Real flatness = l3 > tiny ? l2 / l3 : (l2 > tiny ? inf : Real(1));
  const Real largest = f.extent().maxCoeff();
  if (largest < params.small_extent_ratio * gripper.finger.proximal_length) {
    f.cls = ObjectClass::k3DSmall;  // too small to wrap, whatever its shape
  } else if (elongation >= params.elongation_ratio && elongation >= flatness) {
    f.cls = ObjectClass::k1D;
  } else if (flatness >= params.flatness_ratio) {
    f.cls = ObjectClass::k2D;
  } else {
    f.cls = ObjectClass::k3DLarge;
  }
  *out = f;
  return Status::kOk;
}

}  // namespace slicegrasp
