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

// The area of the points' bounding rectangle, about `c`, in the plane of the
// orthonormal u and v, over every `stride`-th point. The box search's inner
// loop (34 or more calls per turned axis): two dot products per point, not the
// three a full frame's extents would cost.
Real rectangle_area(const PointSet& points, const Vec3& c, const Vec3& u, const Vec3& v,
                    std::size_t stride) noexcept {
  Real ulo = std::numeric_limits<Real>::max(), uhi = std::numeric_limits<Real>::lowest();
  Real vlo = ulo, vhi = uhi;
  for (std::size_t i = 0; i < points.count; i += stride) {
    const Vec3 d = points.point(i) - c;
    const Real a = d.dot(u), b = d.dot(v);
    ulo = std::min(ulo, a);
    uhi = std::max(uhi, a);
    vlo = std::min(vlo, b);
    vhi = std::max(vhi, b);
  }
  return (uhi - ulo) * (vhi - vlo);
}

// The turn of `*a` about its column k that minimises the area of the points'
// bounding rectangle across it (the extent along the column does not change,
// so this is the box volume's minimum along the turn). Columns i = k+1 and
// j = k+2 (mod 3) turn in their plane, so a rotation stays a rotation. The
// area repeats every 90 degrees: a 5-degree grid over [-40, 45] degrees, then
// grids of 1 and 0.2 degrees about the best so far. Returns the relative
// decrease of the area; *a is turned only when it decreases.
Real turn_to_smallest_rectangle(const PointSet& points, const Vec3& c, std::size_t stride, int k,
                                Mat3* a) noexcept {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const Vec3 ai = a->col(i), aj = a->col(j);
  const auto area = [&](Real phi) {
    const Real cs = std::cos(phi), sn = std::sin(phi);
    return rectangle_area(points, c, cs * ai + sn * aj, cs * aj - sn * ai, stride);
  };
  const Real deg = Real(3.14159265358979323846) / Real(180);
  const Real start = area(0);
  Real best = start, best_phi = 0;
  for (int m = -8; m <= 9; ++m) {
    if (m == 0) continue;
    const Real v = area(Real(5 * m) * deg);
    if (v < best) {
      best = v;
      best_phi = Real(5 * m) * deg;
    }
  }
  for (const Real step : {Real(1), Real(0.2)}) {
    const Real centre = best_phi;
    for (int m = -4; m <= 4; ++m) {
      if (m == 0) continue;
      const Real phi = centre + Real(m) * step * deg;
      const Real v = area(phi);
      if (v < best) {
        best = v;
        best_phi = phi;
      }
    }
  }
  if (!(best < start)) return 0;
  const Real cs = std::cos(best_phi), sn = std::sin(best_phi);
  a->col(i) = cs * ai + sn * aj;
  a->col(j) = cs * aj - sn * ai;
  return (start - best) / start;
}

// What measure_about() fills for one frame, so two frames can share a pass.
struct FrameMeasure {
  Vec3 lo = Vec3::Constant(std::numeric_limits<Real>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<Real>::lowest());
  Real r1 = 0, r3 = 0;  // squared radii about e1 and e3

  void add(const Vec3& q) noexcept {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    r1 = std::max(r1, q.y() * q.y() + q.z() * q.z());
    r3 = std::max(r3, q.x() * q.x() + q.y() * q.y());
  }
  void store(const Vec3& centre, const Mat3& axes, Real rho2, ObjectFrame* f) const noexcept {
    f->centroid = centre;
    f->axes = axes;
    f->extent_lo = lo;
    f->extent_hi = hi;
    f->rho = std::sqrt(rho2);
    f->radius_about_e1 = std::sqrt(r1);
    f->radius_about_e3 = std::sqrt(r3);
  }
};

// The points about `centre` measured along each of N frames in one pass:
// out[k] for axes[k]; returns the largest squared distance from the centre
// (rho^2, the same in every frame).
template <std::size_t N>
Real measure_frames(const PointSet& points, const Vec3& centre, const Mat3 (&axes)[N],
                    FrameMeasure (&out)[N]) noexcept {
  Real rho2 = 0;
  for (std::size_t i = 0; i < points.count; ++i) {
    const Vec3 d = points.point(i) - centre;
    for (std::size_t k = 0; k < N; ++k) out[k].add(axes[k].transpose() * d);
    rho2 = std::max(rho2, d.squaredNorm());
  }
  return rho2;
}

// A turned frame to weigh against the PCA one: its columns first..last span
// the ambiguous eigenvalues.
struct TurnedFrame {
  Mat3 axes;
  int first = 0, last = 0;
};

// Axes whose eigenvalues are within params.ambiguity_ratio (r) of each other
// are set by sampling noise, not by the shape: l2 >= r l1 (the span of e1, e2),
// l3 >= r l2 (e2, e3), and all three when l3 >= r^2 l1 (noise splits a cube's
// three unevenly, say 0.89 and 0.99, and a turn about one noise axis alone
// leaves it oblique). Eigenvalues at or below `tiny` are zero (analyse_object's
// threshold). Within that span, turns the frame to the smallest bounding box
// (a box's faces) found on at most 512 of the points, re-orders the turned
// columns by variance (cov), largest first, and gives them canonical signs.
// Returns false when no span is ambiguous (or box_align is off); whether the
// turn is kept is decided on every point by keep_turned().
bool turn_ambiguous_axes(const PointSet& points, const Vec3& c, const Mat3& cov, const Vec3& l,
                         Real tiny, const ClassifierParams& params, const Mat3& axes,
                         TurnedFrame* out) noexcept {
  const Real r = params.ambiguity_ratio;
  const bool all3 = l(2) > tiny && l(2) >= r * r * l(0);
  const bool a12 = all3 || (l(1) > tiny && l(1) >= r * l(0));
  const bool a23 = all3 || (l(2) > tiny && l(2) >= r * l(1));
  if (!params.box_align || (!a12 && !a23)) return false;
  const std::size_t stride = (points.count + 511) / 512;  // the search sees at most 512 points
  Mat3 a = axes;
  if (a12 && a23) {  // all three: turn about each axis in turn while the box shrinks
    for (int round = 0; round < 4; ++round) {
      Real gained = 0;
      for (int k = 0; k < 3; ++k) gained = std::max(gained, turn_to_smallest_rectangle(points, c, stride, k, &a));
      if (!(gained > Real(1e-3))) break;
    }
  } else {
    turn_to_smallest_rectangle(points, c, stride, a12 ? 2 : 0, &a);
  }
  const int first = a12 ? 0 : 1, last = a23 ? 2 : 1;
  for (int x = first; x < last; ++x) {
    for (int y = x + 1; y <= last; ++y) {
      const Real vx = a.col(x).dot(cov * a.col(x)), vy = a.col(y).dot(cov * a.col(y));
      if (vy > vx) {
        const Vec3 t = a.col(x);
        a.col(x) = a.col(y);
        a.col(y) = t;
      }
    }
  }
  const Vec3 e1 = canonical_sign(a.col(0)), e2 = canonical_sign(a.col(1));
  out->axes.col(0) = e1;
  out->axes.col(1) = e2;
  out->axes.col(2) = e1.cross(e2).normalized();
  out->first = first;
  out->last = last;
  return true;
}

// The turn is kept when the turned span's box, measured on every point, is at
// least params.box_align_gain smaller than the PCA one: the product of the
// extents' ratios over the span (so a flat object's zero extent or a huge
// one's overflow does not decide; the re-order permutes the span's columns,
// which leaves the product unchanged).
bool keep_turned(const FrameMeasure& pca, const FrameMeasure& turned, const TurnedFrame& t,
                 const ClassifierParams& params) noexcept {
  const Vec3 before = pca.hi - pca.lo, after = turned.hi - turned.lo;
  Real ratio = 1;
  for (int k = t.first; k <= t.last; ++k) {
    if (!(before(k) > Real(0))) return false;
    ratio *= after(k) / before(k);
  }
  return ratio <= Real(1) - params.box_align_gain;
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
  const Mat3 axes[1] = {f->axes};
  FrameMeasure m[1];
  const Real rho2 = measure_frames(points, centre, axes, m);
  m[0].store(centre, f->axes, rho2, f);
}

Status analyse_object(const PointSet& points, const GripperModel& gripper,
                      const ClassifierParams& params, ObjectFrame* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  const Status v = points.validate();
  if (!ok(v)) return v;
  if (!(params.elongation_ratio > Real(1)) || !(params.flatness_ratio > Real(1)) ||
      !(params.small_extent_ratio > Real(0)) || !std::isfinite(params.elongation_ratio) ||
      !std::isfinite(params.flatness_ratio) || !std::isfinite(params.small_extent_ratio) ||
      !(params.ambiguity_ratio > Real(0)) || !(params.ambiguity_ratio <= Real(1)) ||
      !(params.box_align_gain >= Real(0)) || !(params.box_align_gain < Real(1))) {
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
  const Real l1 = f.eigenvalues(0), l2 = f.eigenvalues(1), l3 = f.eigenvalues(2);
  const Real tiny = l1 * std::numeric_limits<Real>::epsilon() * Real(16);  // a zero eigenvalue
  TurnedFrame turned;
  if (!turn_ambiguous_axes(points, mean, cov, f.eigenvalues, tiny, params, f.axes, &turned)) {
    measure_about(points, mean, &f);
  } else {  // both frames in one pass; the kept one's measure is the frame's
    const Mat3 axes[2] = {f.axes, turned.axes};
    FrameMeasure m[2];
    const Real rho2 = measure_frames(points, mean, axes, m);
    f.box_aligned = keep_turned(m[0], m[1], turned, params);
    const std::size_t kept = f.box_aligned ? 1 : 0;
    m[kept].store(mean, axes[kept], rho2, &f);
  }

  const Real inf = std::numeric_limits<Real>::infinity();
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
