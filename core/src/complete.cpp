// core/src/complete.cpp — see slicegrasp/complete.hpp.
#include "slicegrasp/complete.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Eigenvalues>

namespace slicegrasp {
namespace {

constexpr Real kPi = Real(3.14159265358979323846);
// The frame's votes: at most this many candidate directions (a stride).
constexpr std::size_t kCandidates = 512;
constexpr Real kTail = Real(0.01);
// A second face must hold this much of the sampled normals to fix the frame.
constexpr Real kMinFaceFraction = Real(0.02);
// cos 85 degrees: a face seen more obliquely does not fix the box's extents
// (host.scan.complete's corner views show faces at up to 82 degrees, whose
// extents are right; a 150 x 70 x 8 mm plate seen from 2 cm above its plane
// shows its top at 92 degrees, and 44 of its 70 mm).
constexpr Real kMinIncidenceCos = Real(0.08716);
// A face whose plane passes within this of the viewpoint is edge-on.
constexpr Real kEdgeOnDeg = Real(5);
// The corner test of a seen face (see there).
constexpr Real kCorner = Real(0.15);
constexpr Real kMinCornerRatio = Real(0.25);
// A fitted second axis is kept while its outline is within 2% of the smallest.
constexpr Real kOutlineSlack = Real(1.02);
// 6.75 points expected in each corner (kCorner^2 = 2.25% of the face's);
// from kMinCornerPointsLarge to kMinCornerPoints the corners are 2 kCorner
// wide, 9 or more points expected in each.
constexpr std::size_t kMinCornerPoints = 300;
constexpr std::size_t kMinCornerPointsLarge = 100;
// A side no face shows: the farthest extent of the faces across it.
constexpr Real kEdge = Real(0.005);
// Steps along a hidden face's side beyond which points_to_add saturates.
constexpr Real kMaxSteps = Real(1e6);
constexpr std::uint8_t kNoFace = 0xff;

// The stride that takes at most `most` of n indices (0, s, 2s, ...).
std::size_t stride_for(std::size_t n, std::size_t most) { return std::max<std::size_t>(1, (n + most - 1) / most); }

// The f-quantile (0 <= f <= 1) of v[0..m), which it reorders; m > 0.
Real quantile(Real* v, std::size_t m, Real f) {
  const auto r = static_cast<std::size_t>(std::floor(f * static_cast<Real>(m - 1)));
  std::nth_element(v, v + r, v + m);
  return v[r];
}

// The box frame's view of the cloud: points relative to `origin` (the
// cloud's first point) and normals, mapped by R, each computed whole (as a
// vector) so every pass sees the same bits.
struct Local {
  const PointSet& cloud;
  Mat3 R;
  Vec3 origin;
  Vec3 point(std::size_t i) const {
    const Vec3 p = Vec3(cloud.point(i)) - origin;
    return R * p;
  }
  Vec3 normal(std::size_t i) const {
    const Vec3 m = Vec3(cloud.normal(i)).normalized();
    return R * m;
  }
};

// The f-quantile of value(i) over the points labelled `face` (at least one).
template <class Value>
Real face_quantile(const BoxCompletionWorkspace& ws, std::size_t n, int face, Value value, Real f) {
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (ws.labels[i] == face) ws.values[m++] = value(i);
  }
  return quantile(ws.values.data, m, f);
}

// The direction (a unit vector) that the most of the sample's normals lie
// within acos(cos_tol) of, among those for which `allowed` holds: each
// allowed normal of a stride votes. Signed: a face's normals, oriented toward
// the viewpoint, agree in sign, and the opposite face (when a cloud shows
// both) is another face. Returns false when fewer than `min_votes` agree.
template <class Allowed>
bool dominant_normal(const Vec3* normals, std::size_t m, Real cos_tol, std::size_t min_votes, Allowed allowed,
                     Vec3* axis) {
  const std::size_t step = stride_for(m, kCandidates);
  std::size_t best_votes = 0;
  for (std::size_t c = 0; c < m; c += step) {
    if (!allowed(normals[c])) continue;
    std::size_t votes = 0;
    for (std::size_t i = 0; i < m; ++i) votes += normals[i].dot(normals[c]) >= cos_tol ? 1u : 0u;
    if (votes > best_votes) best_votes = votes, *axis = normals[c];
  }
  return best_votes >= min_votes && best_votes > 0;
}

// The normal of the face whose sampled normals lie within acos(cos_tol) of
// `axis` (signed, as in dominant_normal()): the least principal direction of
// those points' positions, fitted twice, the second time without the points
// farther than `plane_tol` from the first plane (a face's points fix its
// plane far better than their normals, each estimated from a dozen noisy
// neighbours, and blended near the edges). `in` is scratch of m flags.
Vec3 fit_face(const Vec3* points, const Vec3* normals, std::size_t m, std::uint8_t* in, Vec3 axis, Real cos_tol,
              Real plane_tol) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < m; ++i) {
    in[i] = normals[i].dot(axis) >= cos_tol ? 1 : 0;
    count += in[i];
  }
  for (int pass = 0; pass < 2 && count >= 3; ++pass) {
    Vec3 c = Vec3::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      if (in[i]) c += points[i];
    }
    c /= static_cast<Real>(count);
    Mat3 cov = Mat3::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      if (in[i]) cov += (points[i] - c) * (points[i] - c).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
    const Vec3 fitted = es.eigenvectors().col(0).normalized();
    axis = fitted.dot(axis) < 0 ? Vec3(-fitted) : fitted;
    count = 0;
    for (std::size_t i = 0; i < m; ++i) {
      if (in[i] && !(std::abs((points[i] - c).dot(axis)) <= plane_tol)) in[i] = 0;
      count += in[i];
    }
  }
  return axis;
}

// The area of the rectangle (sides along the unit vectors a and b, at the
// kTail and 1 - kTail quantiles) around the m points projected onto their
// plane; pa and pb are scratch of m values each.
Real outline_area(const Vec3* points, std::size_t m, Real* pa, Real* pb, const Vec3& a, const Vec3& b) {
  for (std::size_t i = 0; i < m; ++i) pa[i] = points[i].dot(a), pb[i] = points[i].dot(b);
  return (quantile(pa, m, 1 - kTail) - quantile(pa, m, kTail)) * (quantile(pb, m, 1 - kTail) - quantile(pb, m, kTail));
}

// The in-plane direction u (unit, perpendicular to `axis`) whose rectangle
// (u, axis x u) around the points projected along `axis` has the least area:
// 0.5-degree steps over [0, 90), then 0.01-degree steps around the best. The
// rectangle's sides are quantiles (kTail, 1 - kTail) of the points, so a few
// stray returns beyond the outline do not turn it.
Vec3 min_area_side(const Vec3* points, std::size_t m, Real* pa, Real* pb, const Vec3& axis) {
  const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const auto area = [&](Real theta) {
    const Vec3 u = std::cos(theta) * e1 + std::sin(theta) * e2;
    return outline_area(points, m, pa, pb, u, axis.cross(u));
  };
  const Real deg = kPi / Real(180);
  Real best = 0, best_area = area(0);
  for (int k = 1; k < 180; ++k) {
    const Real ar = area(Real(0.5) * static_cast<Real>(k) * deg);
    if (ar < best_area) best_area = ar, best = Real(0.5) * static_cast<Real>(k) * deg;
  }
  const Real coarse = best;
  for (int k = -50; k <= 50; ++k) {
    const Real t = coarse + Real(0.01) * static_cast<Real>(k) * deg;
    const Real ar = area(t);
    if (ar < best_area) best_area = ar, best = t;
  }
  return (std::cos(best) * e1 + std::sin(best) * e2).normalized();
}

bool in_range(Real v, Real lo_open, Real hi_closed) { return v > lo_open && v <= hi_closed; }

// Finite and within kBoxMaxExtent on every axis (maxCoeff() need not see a NaN).
bool within_extent(const Vec3& d) { return d.allFinite() && d.cwiseAbs().maxCoeff() <= kBoxMaxExtent; }

// Grid steps along an extent at `spacing`, at least 1 (kMaxSteps + 1 when too many).
Real grid_steps(Real extent, Real spacing) {
  const Real s = std::max(Real(1), std::round(extent / spacing));
  return s <= kMaxSteps ? s : kMaxSteps + 1;
}

}  // namespace

Status BoxCompletionParams::validate() const noexcept {
  const bool good = angle_tol_deg > Real(0) && angle_tol_deg < Real(45) &&
                    in_range(min_normal_fraction, Real(0), Real(1)) && surface_tol > Real(0) &&
                    std::isfinite(surface_tol) && in_range(min_surface_fraction, Real(0), Real(1));
  return good ? Status::kOk : Status::kInvalidArgument;
}

const char* to_string(BoxVerdict v) noexcept {
  switch (v) {
    case BoxVerdict::kTooFewPoints: return "too few points";
    case BoxVerdict::kNotBox: return "not a box";
    case BoxVerdict::kCornerEmpty: return "a corner empty";
    case BoxVerdict::kNotOneView: return "not one view";
    case BoxVerdict::kNoHiddenFace: return "no hidden face";
    case BoxVerdict::kComplete: return "complete";
  }
  return "unknown";
}

Status analyse_box_scan(const PointSet& cloud, const Vec3& viewpoint, const BoxCompletionParams& o,
                        const BoxCompletionWorkspace& ws, BoxCompletion* out) noexcept {
  if (out == nullptr || !ok(o.validate()) || !ok(cloud.validate()) || !cloud.has_normals() ||
      !viewpoint.allFinite() || ws.sample_points.size != ws.sample_normals.size ||
      ws.sample_values.size < 2 * ws.sample_points.size) {
    return Status::kInvalidArgument;
  }
  const std::size_t n = cloud.count;
  if (n > ws.values.size || n > ws.labels.size || ws.sample_points.size < kBoxMinPoints) {
    return Status::kCapacityExceeded;
  }
  // Every coordinate relative to the first point: a map frame's 5,000 km
  // offsets cancel before any square is taken. With a finite origin, a point
  // that is not finite is not within the extent either, so one pass checks both.
  const Vec3 origin = n > 0 ? Vec3(cloud.point(0)) : Vec3::Zero();
  if (!origin.allFinite() || (n > 0 && !within_extent(viewpoint - origin))) return Status::kInvalidArgument;
  for (std::size_t i = 0; i < n; ++i) {
    if (!within_extent(Vec3(cloud.point(i)) - origin) || !cloud.normal(i).allFinite()) return Status::kInvalidArgument;
  }
  *out = BoxCompletion{};
  if (n < kBoxMinPoints) return Status::kOk;

  const Real cos_tol = std::cos(o.angle_tol_deg * kPi / Real(180));
  const Real sin_tol = std::sin(o.angle_tol_deg * kPi / Real(180));
  const std::size_t step = stride_for(n, ws.sample_points.size);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += step, ++m) {
    ws.sample_normals[m] = Vec3(cloud.normal(i)).normalized();
    ws.sample_points[m] = Vec3(cloud.point(i)) - origin;
  }
  const Vec3* ps = ws.sample_points.data;
  const Vec3* ns = ws.sample_normals.data;
  Real* pa = ws.sample_values.data;
  Real* pb = ws.sample_values.data + m;

  // The box frame: the face most normals agree on, then a second face at
  // right angles to it if one is seen, else the outline's smallest rectangle.
  const Real plane_tol = Real(1.5) * o.surface_tol;
  const auto min_votes = static_cast<std::size_t>(std::ceil(kMinFaceFraction * static_cast<Real>(m)));
  Vec3 a1 = Vec3::UnitZ(), a2 = Vec3::UnitX();
  dominant_normal(ns, m, cos_tol, 1, [](const Vec3&) { return true; }, &a1);
  a1 = fit_face(ps, ns, m, ws.labels.data, a1, cos_tol, plane_tol);
  if (dominant_normal(ns, m, cos_tol, std::max(min_votes, kBoxMinPoints),
                      [&](const Vec3& v) { return std::abs(v.dot(a1)) <= sin_tol; }, &a2)) {
    a2 = fit_face(ps, ns, m, ws.labels.data, a2, cos_tol, plane_tol);
  }
  // The outline seen along a1 is the box's rectangle: a second face's fit
  // that gives a clearly larger one than the smallest rectangle's sides (a
  // thin square plate's rim, a face seen at a grazing angle: 18-29 degrees
  // off) gives way to them.
  const Vec3 a2_perp = a2 - a2.dot(a1) * a1;
  const Vec3 a2_outline = min_area_side(ps, m, pa, pb, a1);
  if (std::abs(a2.dot(a1)) <= sin_tol && a2_perp.norm() > Real(0.5) &&
      outline_area(ps, m, pa, pb, a2_perp.normalized(), a1.cross(a2_perp).normalized()) <=
          kOutlineSlack * outline_area(ps, m, pa, pb, a2_outline, a1.cross(a2_outline).normalized())) {
    a2 = a2_perp.normalized();
  } else {
    a2 = a2_outline;
  }
  Mat3 R;  // rows: the axes
  R.row(0) = a1.transpose();
  R.row(1) = a2.transpose();
  R.row(2) = a1.cross(a2).normalized().transpose();
  out->axes = R;
  out->verdict = BoxVerdict::kNotBox;
  const Local local{cloud, R, origin};
  const Vec3 shift = R * origin;  // box-frame coordinates of the outputs: R p = R (p - origin) + shift

  // Box-likeness, on every point. The extents by quantiles (1% and 99%):
  // range noise and mixed pixels at the outline put a few points
  // millimetres beyond the faces.
  std::size_t on_axis = 0;
  for (std::size_t i = 0; i < n; ++i) on_axis += local.normal(i).cwiseAbs().maxCoeff() >= cos_tol ? 1u : 0u;
  Vec3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < n; ++i) ws.values[i] = local.point(i)[k];
    lo[k] = quantile(ws.values.data, n, kTail);
    hi[k] = quantile(ws.values.data, n, 1 - kTail);
  }
  out->extent_lo = lo + shift;
  out->extent_hi = hi + shift;
  Vec3 size = hi - lo;
  const Real tol = std::max(o.surface_tol, Real(0.02) * size.maxCoeff());
  std::size_t on_surface = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = local.point(i);
    const Vec3 d = (q - lo).cwiseAbs().cwiseMin((hi - q).cwiseAbs());
    on_surface += d.minCoeff() <= tol ? 1u : 0u;
  }
  out->normal_fraction = static_cast<Real>(on_axis) / static_cast<Real>(n);
  out->surface_fraction = static_cast<Real>(on_surface) / static_cast<Real>(n);
  if (out->normal_fraction < o.min_normal_fraction || out->surface_fraction < o.min_surface_fraction) {
    return Status::kOk;
  }

  // The seen faces: face j = 2k + side holds the points whose normal is
  // along axis k with that sign and that lie on that face's plane.
  std::size_t face_count[6] = {0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    ws.labels[i] = kNoFace;
    const Vec3 v = local.normal(i);
    int k = 0;
    v.cwiseAbs().maxCoeff(&k);
    if (std::abs(v[k]) < cos_tol) continue;
    const int side = v[k] > 0 ? 1 : 0;
    const Real plane = side ? hi[k] : lo[k];
    if (std::abs(local.point(i)[k] - plane) <= tol) {
      ws.labels[i] = static_cast<std::uint8_t>(2 * k + side);
      ++face_count[2 * k + side];
    }
  }
  // The box's planes. A seen face (kBoxMinPoints or more points): the median
  // of its points along its axis. A side no face shows: the farthest extent
  // (quantile kEdge) of the points of the faces at right angles to it.
  bool known[3][2] = {};
  Vec3 plane_lo = lo, plane_hi = hi;
  for (int k = 0; k < 3; ++k) {
    for (int side = 0; side < 2; ++side) {
      if (face_count[2 * k + side] < kBoxMinPoints) continue;
      (side ? plane_hi : plane_lo)[k] =
          face_quantile(ws, n, 2 * k + side, [&](std::size_t i) { return local.point(i)[k]; }, Real(0.5));
      known[k][side] = true;
    }
  }
  // A face seen at a grazing angle shows only its near part (its far points
  // thin out and end before its edge): it fixes its plane, not the box's
  // extent along it. Its median cosine of incidence must be kMinIncidenceCos.
  const Vec3 eye = R * (viewpoint - origin);
  bool frontal[6] = {};
  for (int j = 0; j < 6; ++j) {
    if (face_count[j] < kBoxMinPoints) continue;
    Vec3 a = Vec3::Zero();
    a[j / 2] = j % 2 ? Real(1) : Real(-1);
    frontal[j] = face_quantile(
                     ws, n, j, [&](std::size_t i) { return a.dot((eye - local.point(i)).normalized()); },
                     Real(0.5)) >= kMinIncidenceCos;
  }
  for (int k = 0; k < 3; ++k) {
    for (int side = 0; side < 2; ++side) {
      if (known[k][side]) continue;
      bool any = false;
      Real edge = side ? -std::numeric_limits<Real>::max() : std::numeric_limits<Real>::max();
      for (int j = 0; j < 6; ++j) {
        if (j / 2 == k || face_count[j] < kBoxMinPoints || !frontal[j]) continue;
        const Real e = face_quantile(ws, n, j, [&](std::size_t i) { return local.point(i)[k]; },
                                     side ? 1 - kEdge : kEdge);
        edge = side ? std::max(edge, e) : std::min(edge, e);
        any = true;
      }
      if (!any) continue;
      (side ? plane_hi : plane_lo)[k] = edge;
      known[k][side] = true;
    }
  }
  lo = plane_lo, hi = plane_hi;
  size = hi - lo;
  out->lo = lo + shift;
  out->hi = hi + shift;
  out->verdict = BoxVerdict::kCornerEmpty;

  // A seen face of a box fills its rectangle to every corner; a cylinder's
  // cap seen from above is a disc, whose square's corners are empty (and
  // passes both box tests, its side seen at a grazing angle); a wedge's or an
  // L's side leaves one corner empty. In each frontal face with
  // kMinCornerPoints, each corner square (kCorner of each side) holds kCorner^2
  // of a uniform rectangle's points: each must hold a point and
  // kMinCornerRatio of that share (with fewer points, see below).
  Real least = std::numeric_limits<Real>::max();
  int least_face = -1;
  bool failed = false;
  for (int j = 0; j < 6; ++j) {
    if (face_count[j] < kMinCornerPointsLarge || !frontal[j]) continue;
    const int k = j / 2, u = (k + 1) % 3, w = (k + 2) % 3;
    if (!(size[u] > 0 && size[w] > 0)) continue;
    // A face of fewer points gets corners twice as wide: they still lie in an
    // L's notch or beyond a triangle's hypotenuse, no longer outside a disc.
    const Real corner_side = face_count[j] >= kMinCornerPoints ? kCorner : 2 * kCorner;
    const Real cu = corner_side * size[u], cw = corner_side * size[w];
    std::size_t corner[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      if (ws.labels[i] != j) continue;
      const Vec3 q = local.point(i);
      const int a = q[u] < lo[u] + cu ? 0 : q[u] > hi[u] - cu ? 1 : -1;
      const int b = q[w] < lo[w] + cw ? 0 : q[w] > hi[w] - cw ? 1 : -1;
      if (a >= 0 && b >= 0) ++corner[2 * a + b];
    }
    const Real share = corner_side * corner_side * static_cast<Real>(face_count[j]);
    for (const std::size_t c : corner) {
      const Real ratio = static_cast<Real>(c) / share;
      if (ratio < least) least = ratio, least_face = j;
      // At least one point, and kMinCornerRatio of the share: an empty corner
      // of a rectangle's face has odds exp(-share) < 0.12% at 300 points.
      if (static_cast<Real>(c) < std::max(Real(1), kMinCornerRatio * share)) failed = true;
    }
  }
  out->corner_ratio = least_face < 0 ? Real(0) : least;
  out->corner_face = least_face;
  if (failed) return Status::kOk;
  out->box_like = true;

  // The hidden faces: those the viewpoint is behind. Each is sampled as a grid
  // at the seen faces' spacing, when its plane and its sides are known and
  // the box has depth across it.
  Real spacing = 0;
  {
    std::size_t most = 0;
    for (int j = 0; j < 6; ++j) {
      const int k = j / 2;
      const Real area = size[(k + 1) % 3] * size[(k + 2) % 3];
      if (face_count[j] > most && area > 0) {
        most = face_count[j];
        spacing = std::sqrt(area / static_cast<Real>(face_count[j]));
      }
    }
  }
  spacing = std::min(std::max(spacing, Real(0.5e-3)), Real(5e-3));
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, w = (k + 2) % 3;
    for (int side = 1; side >= 0; --side) {
      const Real plane = side ? hi[k] : lo[k];
      if ((side ? eye[k] - plane : plane - eye[k]) > 0) continue;  // seen from here
      {
        // Edge-on (the viewpoint within kEdgeOnDeg of its plane, as a camera
        // just above a box's top sees it): neither seen nor hidden; a plane
        // fitted a degree off would put the camera on either side of it.
        Vec3 centre = (lo + hi) / 2;
        centre[k] = plane;
        if (std::abs(eye[k] - plane) < std::sin(kEdgeOnDeg * kPi / Real(180)) * (eye - centre).norm()) continue;
      }
      const auto bit = static_cast<std::uint8_t>(1u << (2 * k + side));
      if (!known[k][0] || !known[k][1] || size[k] < 2 * tol) {
        out->no_depth = static_cast<std::uint8_t>(out->no_depth | bit);
      } else if (!known[u][0] || !known[u][1] || !known[w][0] || !known[w][1]) {
        out->no_sides = static_cast<std::uint8_t>(out->no_sides | bit);
      } else {
        // Points on it, away from its edges (where the seen faces meet it):
        // the cloud is not one view, and the face is not hidden.
        const Real iu = std::min(2 * tol, Real(0.25) * size[u]), iw = std::min(2 * tol, Real(0.25) * size[w]);
        std::size_t on = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const Vec3 q = local.point(i);
          on += std::abs(q[k] - plane) <= tol && q[u] > lo[u] + iu && q[u] < hi[u] - iu && q[w] > lo[w] + iw &&
                        q[w] < hi[w] - iw
                    ? 1u
                    : 0u;
        }
        if (on >= kBoxMinPoints) {
          out->occupied = static_cast<std::uint8_t>(out->occupied | bit);
        } else {
          out->hidden = static_cast<std::uint8_t>(out->hidden | bit);
        }
      }
    }
  }
  if (out->occupied != 0) {
    out->verdict = BoxVerdict::kNotOneView;
    out->hidden = 0;
    return Status::kOk;
  }
  if (out->hidden == 0) {
    out->verdict = BoxVerdict::kNoHiddenFace;
    return Status::kOk;
  }
  // Counted in 64 bits: six faces of (10^6 + 1)^2 points fit, and a count
  // beyond size_t (32 bits on a Cortex-M) saturates instead of wrapping.
  std::uint64_t added = 0;
  bool saturated = false;
  for (int j = 0; j < 6; ++j) {
    if (!(out->hidden & (1u << j))) continue;
    const int k = j / 2;
    const Real su = grid_steps(size[(k + 1) % 3], spacing), sw = grid_steps(size[(k + 2) % 3], spacing);
    saturated = saturated || su > kMaxSteps || sw > kMaxSteps;
    if (!saturated) added += (static_cast<std::uint64_t>(su) + 1) * (static_cast<std::uint64_t>(sw) + 1);
    ++out->faces_added;
  }
  saturated = saturated || added > static_cast<std::uint64_t>(std::numeric_limits<std::size_t>::max());
  out->verdict = BoxVerdict::kComplete;
  out->spacing = spacing;
  out->points_to_add = saturated ? std::numeric_limits<std::size_t>::max() : static_cast<std::size_t>(added);
  return Status::kOk;
}

Status write_box_faces(const BoxCompletion& box, Real* xyz, Real* normals, std::size_t capacity) noexcept {
  if (box.verdict != BoxVerdict::kComplete || xyz == nullptr || normals == nullptr) return Status::kInvalidArgument;
  if (box.points_to_add > capacity) return Status::kCapacityExceeded;
  const Mat3 Rt = box.axes.transpose();
  const Vec3 size = box.hi - box.lo;
  std::size_t at = 0;
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, w = (k + 2) % 3;
    for (int side = 1; side >= 0; --side) {
      if (!(box.hidden & (1u << (2 * k + side)))) continue;
      const auto nu = static_cast<std::size_t>(grid_steps(size[u], box.spacing));
      const auto nw = static_cast<std::size_t>(grid_steps(size[w], box.spacing));
      Vec3 a = Vec3::Zero();
      a[k] = side ? Real(1) : Real(-1);
      const Vec3 aw = Rt * a;
      for (std::size_t iu = 0; iu <= nu; ++iu) {
        for (std::size_t iw = 0; iw <= nw; ++iw) {
          Vec3 q;
          q[k] = side ? box.hi[k] : box.lo[k];
          q[u] = box.lo[u] + size[u] * static_cast<Real>(iu) / static_cast<Real>(nu);
          q[w] = box.lo[w] + size[w] * static_cast<Real>(iw) / static_cast<Real>(nw);
          const Vec3 pw = Rt * q;
          for (int c = 0; c < 3; ++c) xyz[3 * at + static_cast<std::size_t>(c)] = pw[c];
          for (int c = 0; c < 3; ++c) normals[3 * at + static_cast<std::size_t>(c)] = aw[c];
          ++at;
        }
      }
    }
  }
  return Status::kOk;
}

}  // namespace slicegrasp
