// host_tools/complete.cpp — see complete.hpp.
#include "complete.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace slicegrasp {
namespace hostio {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMinPoints = 50;
// Voting and the rectangle search read at most this many points (a stride
// through the cloud), so a 2,000,000-point cloud costs what 20,000 do.
constexpr std::size_t kSampled = 20000;
constexpr std::size_t kCandidates = 512;
constexpr double kTail = 0.01;
// A second face must hold this much of the sampled normals to fix the frame.
constexpr double kMinFaceFraction = 0.02;
// cos 85 degrees: a face seen more obliquely does not fix the box's extents
// (host.scan.complete's corner views show faces at up to 82 degrees, whose
// extents are right; a 150 x 70 x 8 mm plate seen from 2 cm above its plane
// shows its top at 92 degrees, and 44 of its 70 mm).
constexpr double kMinIncidenceCos = 0.08716;
// A face whose plane passes within this of the viewpoint is edge-on.
constexpr double kEdgeOnDeg = 5;
// The corner test of a seen face (see there).
constexpr double kCorner = 0.15;
constexpr double kMinCornerRatio = 0.25;
// A fitted second axis is kept while its outline is within 2% of the smallest.
constexpr double kOutlineSlack = 1.02;
// 6.75 points expected in each corner (kCorner^2 = 2.25% of the face's);
// from kMinCornerPointsLarge to kMinCornerPoints the corners are 2 kCorner
// wide, 9 or more points expected in each.
constexpr std::size_t kMinCornerPoints = 300;
constexpr std::size_t kMinCornerPointsLarge = 100;

using Vec3 = Eigen::Vector3d;

Vec3 at(const std::vector<double>& v, std::size_t i) { return Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]); }

// The indices 0, s, 2s, ... below n, at most `most` of them.
std::vector<std::size_t> strided(std::size_t n, std::size_t most) {
  const std::size_t step = std::max<std::size_t>(1, (n + most - 1) / most);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; i += step) out.push_back(i);
  return out;
}

// The f-quantile (0 <= f <= 1) of v, which it reorders; v not empty.
double quantile(std::vector<double>& v, double f) {
  const auto r = static_cast<std::ptrdiff_t>(std::floor(f * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + r, v.end());
  return v[static_cast<std::size_t>(r)];
}

// The f-quantile of value(i) over the indices in `idx` (not empty).
template <class Value>
double quantile_of(const std::vector<std::size_t>& idx, Value value, double f) {
  std::vector<double> v;
  v.reserve(idx.size());
  for (const std::size_t i : idx) v.push_back(value(i));
  return quantile(v, f);
}

// The direction (a unit vector) that the most of `normals` lie within
// acos(cos_tol) of, among those for which `allowed` holds: each allowed
// normal of a stride votes. Signed: a face's normals, oriented toward the
// viewpoint, agree in sign, and the opposite face (when a cloud shows both)
// is another face. Returns false when fewer than `min_votes` agree.
template <class Allowed>
bool dominant_normal(const std::vector<Vec3>& normals, double cos_tol, std::size_t min_votes, Allowed allowed,
                     Vec3* axis) {
  const std::vector<std::size_t> cand = strided(normals.size(), kCandidates);
  std::size_t best_votes = 0;
  for (const std::size_t c : cand) {
    if (!allowed(normals[c])) continue;
    std::size_t votes = 0;
    for (const Vec3& n : normals) votes += n.dot(normals[c]) >= cos_tol ? 1u : 0u;
    if (votes > best_votes) best_votes = votes, *axis = normals[c];
  }
  return best_votes >= min_votes && best_votes > 0;
}

// The normal of the face whose normals lie within acos(cos_tol) of `axis`
// (signed, as in dominant_normal()):
// the least principal direction of those points' positions, fitted twice,
// the second time without the points farther than `plane_tol` from the
// first plane (a face's points fix its plane far better than their normals,
// each estimated from a dozen noisy neighbours, and blended near the edges).
Vec3 fit_face(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, Vec3 axis, double cos_tol,
              double plane_tol) {
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (normals[i].dot(axis) >= cos_tol) in.push_back(i);
  }
  for (int pass = 0; pass < 2 && in.size() >= 3; ++pass) {
    Vec3 c = Vec3::Zero();
    for (const std::size_t i : in) c += points[i];
    c /= static_cast<double>(in.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const std::size_t i : in) cov += (points[i] - c) * (points[i] - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Vec3 fitted = es.eigenvectors().col(0).normalized();
    axis = fitted.dot(axis) < 0 ? Vec3(-fitted) : fitted;
    std::vector<std::size_t> kept;
    for (const std::size_t i : in) {
      if (std::abs((points[i] - c).dot(axis)) <= plane_tol) kept.push_back(i);
    }
    in.swap(kept);
  }
  return axis;
}

// The area of the rectangle (sides along the unit vectors a and b, at the
// kTail and 1 - kTail quantiles) around `points` projected onto their plane.
double outline_area(const std::vector<Vec3>& points, const Vec3& a, const Vec3& b) {
  std::vector<double> pa(points.size()), pb(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) pa[i] = points[i].dot(a), pb[i] = points[i].dot(b);
  return (quantile(pa, 1 - kTail) - quantile(pa, kTail)) * (quantile(pb, 1 - kTail) - quantile(pb, kTail));
}

// The in-plane direction u (unit, perpendicular to `axis`) whose rectangle
// (u, axis x u) around the points projected along `axis` has the least area:
// 0.5-degree steps over [0, 90), then 0.01-degree steps around the best. The
// rectangle's sides are quantiles (kTail, 1 - kTail) of the points, so a few
// stray returns beyond the outline do not turn it.
Vec3 min_area_side(const std::vector<Vec3>& points, const Vec3& axis) {
  const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const auto area = [&](double theta) {
    const Vec3 u = std::cos(theta) * e1 + std::sin(theta) * e2;
    return outline_area(points, u, axis.cross(u));
  };
  const double deg = kPi / 180;
  double best = 0, best_area = area(0);
  for (int k = 1; k < 180; ++k) {
    const double ar = area(0.5 * k * deg);
    if (ar < best_area) best_area = ar, best = 0.5 * k * deg;
  }
  const double coarse = best;
  for (int k = -50; k <= 50; ++k) {
    const double t = coarse + 0.01 * k * deg;
    const double ar = area(t);
    if (ar < best_area) best_area = ar, best = t;
  }
  return (std::cos(best) * e1 + std::sin(best) * e2).normalized();
}

std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string mm(double m) { return fixed1(m * 1000); }

std::string percent(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f%%", f * 100);
  return b;
}

// "60.0 x 40.0 x 100.0 mm"
std::string box_size(const Vec3& size) { return mm(size[0]) + " x " + mm(size[1]) + " x " + mm(size[2]) + " mm"; }

// The face normal to axis k (0..2) on its side (1: +), as messages name it: "+axis 2".
std::string face_name(int k, int side) { return std::string(side ? "+" : "-") + "axis " + std::to_string(k + 1); }

}  // namespace

BoxCompletion complete_box_scan(LoadedPoints& obj, const double viewpoint[3], const BoxCompletionOptions& o) {
  if (!(o.angle_tol_deg > 0 && o.angle_tol_deg < 45) || !(o.min_normal_fraction > 0 && o.min_normal_fraction <= 1) ||
      !(o.surface_tol_m > 0 && std::isfinite(o.surface_tol_m)) ||
      !(o.min_surface_fraction > 0 && o.min_surface_fraction <= 1)) {
    throw std::invalid_argument("box completion: an option is out of range (complete.hpp)");
  }
  const std::size_t n = obj.count;
  if (obj.xyz.size() != 3 * n || obj.normals.size() != 3 * n) {
    throw std::invalid_argument("box completion: needs one normal per point (" + std::to_string(n) + " points, " +
                                std::to_string(obj.normals.size() / 3) + " normals)");
  }
  BoxCompletion out;
  if (n < kMinPoints) {
    out.reason = "not completed: " + std::to_string(n) + (n == 1 ? " point" : " points") + ", fewer than " +
                 std::to_string(kMinPoints);
    return out;
  }
  const double cos_tol = std::cos(o.angle_tol_deg * kPi / 180);
  const std::vector<std::size_t> sample = strided(n, kSampled);
  std::vector<Vec3> ns, ps;
  for (const std::size_t i : sample) {
    ns.push_back(at(obj.normals, i).normalized());
    ps.push_back(at(obj.xyz, i));
  }

  // The box frame: the face most normals agree on, then a second face at
  // right angles to it if one is seen, else the outline's smallest rectangle.
  Eigen::Matrix3d R;  // rows: the axes
  const double plane_tol = 1.5 * o.surface_tol_m;
  const double sin_tol = std::sin(o.angle_tol_deg * kPi / 180);
  const auto min_votes = static_cast<std::size_t>(std::ceil(kMinFaceFraction * static_cast<double>(ns.size())));
  Vec3 a1 = Vec3::UnitZ(), a2 = Vec3::UnitX();
  dominant_normal(ns, cos_tol, 1, [](const Vec3&) { return true; }, &a1);
  a1 = fit_face(ps, ns, a1, cos_tol, plane_tol);
  if (dominant_normal(ns, cos_tol, std::max<std::size_t>(min_votes, kMinPoints),
                      [&](const Vec3& m) { return std::abs(m.dot(a1)) <= sin_tol; }, &a2)) {
    a2 = fit_face(ps, ns, a2, cos_tol, plane_tol);
  }
  // The outline seen along a1 is the box's rectangle: a second face's fit
  // that gives a clearly larger one than the smallest rectangle's sides (a
  // thin square plate's rim, a face seen at a grazing angle: 18-29 degrees
  // off) gives way to them.
  const Vec3 a2_perp = a2 - a2.dot(a1) * a1;
  const Vec3 a2_outline = min_area_side(ps, a1);
  if (std::abs(a2.dot(a1)) <= sin_tol && a2_perp.norm() > 0.5 &&
      outline_area(ps, a2_perp.normalized(), a1.cross(a2_perp).normalized()) <=
          kOutlineSlack * outline_area(ps, a2_outline, a1.cross(a2_outline).normalized())) {
    a2 = a2_perp.normalized();
  } else {
    a2 = a2_outline;
  }
  R.row(0) = a1.transpose();
  R.row(1) = a2.transpose();
  R.row(2) = a1.cross(a2).normalized().transpose();
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) out.axes[k][j] = R(k, j);
  }

  // Box-likeness, on every point.
  std::vector<Vec3> local(n), lnorm(n);
  Vec3 lo, hi;
  std::size_t on_axis = 0;
  for (std::size_t i = 0; i < n; ++i) {
    local[i] = R * at(obj.xyz, i);
    lnorm[i] = R * at(obj.normals, i).normalized();
    on_axis += lnorm[i].cwiseAbs().maxCoeff() >= cos_tol ? 1u : 0u;
  }
  // The extents by quantiles (1% and 99%): range noise and mixed pixels
  // at the outline put a few points millimetres beyond the faces.
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c(n);
    for (std::size_t i = 0; i < n; ++i) c[i] = local[i][k];
    lo[k] = quantile(c, kTail);
    hi[k] = quantile(c, 1 - kTail);
  }
  Vec3 size = hi - lo;
  const double tol = std::max(o.surface_tol_m, 0.02 * size.maxCoeff());
  std::size_t on_surface = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = (local[i] - lo).cwiseAbs().cwiseMin((hi - local[i]).cwiseAbs());
    on_surface += d.minCoeff() <= tol ? 1u : 0u;
  }
  out.normal_fraction = static_cast<double>(on_axis) / static_cast<double>(n);
  out.surface_fraction = static_cast<double>(on_surface) / static_cast<double>(n);
  const std::string box = box_size(size);
  if (out.normal_fraction < o.min_normal_fraction || out.surface_fraction < o.min_surface_fraction) {
    out.reason = "not completed: not a box (" + percent(out.normal_fraction) + " of the normals within " +
                 fixed1(o.angle_tol_deg) + " deg of a box axis, " + percent(o.min_normal_fraction) +
                 " needed; " + percent(out.surface_fraction) + " of the points on the faces of its " + box +
                 " bounding box, " + percent(o.min_surface_fraction) + " needed)";
    return out;
  }
  out.box_like = true;

  // The seen faces: face (k, side) holds the points whose normal is along
  // axis k with that sign and that lie on that face's plane.
  std::array<std::vector<std::size_t>, 6> face;
  for (std::size_t i = 0; i < n; ++i) {
    int k = 0;
    lnorm[i].cwiseAbs().maxCoeff(&k);
    if (std::abs(lnorm[i][k]) < cos_tol) continue;
    const int side = lnorm[i][k] > 0 ? 1 : 0;
    const double plane = side ? hi[k] : lo[k];
    if (std::abs(local[i][k] - plane) <= tol) face[static_cast<std::size_t>(2 * k + side)].push_back(i);
  }
  // The box's planes. A seen face (kMinPoints or more points): the median of
  // its points along its axis. A side no face shows: the farthest extent
  // (quantile kEdge) of the points of the faces at right angles to it.
  constexpr double kEdge = 0.005;
  bool known[3][2] = {};
  Vec3 plane_lo = lo, plane_hi = hi;
  for (int k = 0; k < 3; ++k) {
    for (int side = 0; side < 2; ++side) {
      const std::vector<std::size_t>& f = face[static_cast<std::size_t>(2 * k + side)];
      if (f.size() < kMinPoints) continue;
      (side ? plane_hi : plane_lo)[k] = quantile_of(f, [&](std::size_t i) { return local[i][k]; }, 0.5);
      known[k][side] = true;
    }
  }
  // A face seen at a grazing angle shows only its near part (its far points
  // thin out and end before its edge): it fixes its plane, not the box's
  // extent along it. Its median cosine of incidence must be kMinIncidenceCos.
  const Vec3 eye = R * Vec3(viewpoint[0], viewpoint[1], viewpoint[2]);
  bool frontal[6] = {};
  for (int j = 0; j < 6; ++j) {
    const std::vector<std::size_t>& f = face[static_cast<std::size_t>(j)];
    if (f.size() < kMinPoints) continue;
    Vec3 m = Vec3::Zero();
    m[j / 2] = j % 2 ? 1 : -1;
    frontal[j] =
        quantile_of(f, [&](std::size_t i) { return m.dot((eye - local[i]).normalized()); }, 0.5) >= kMinIncidenceCos;
  }
  for (int k = 0; k < 3; ++k) {
    for (int side = 0; side < 2; ++side) {
      if (known[k][side]) continue;
      bool any = false;
      double edge = side ? -1e300 : 1e300;
      for (int j = 0; j < 6; ++j) {
        const std::vector<std::size_t>& f = face[static_cast<std::size_t>(j)];
        if (j / 2 == k || f.size() < kMinPoints || !frontal[j]) continue;
        const double e = quantile_of(f, [&](std::size_t i) { return local[i][k]; }, side ? 1 - kEdge : kEdge);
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
  for (int k = 0; k < 3; ++k) out.lo[k] = lo[k], out.hi[k] = hi[k];
  const std::string fitted = box_size(size);

  // A seen face of a box fills its rectangle to every corner; a cylinder's
  // cap seen from above is a disc, whose square's corners are empty (and
  // passes both box tests, its side seen at a grazing angle); a wedge's or an
  // L's side leaves one corner empty. In each frontal face with
  // kMinCornerPoints, each corner square (kCorner of each side) holds kCorner^2
  // of a uniform rectangle's points: each must hold a point and
  // kMinCornerRatio of that share (with fewer points, see below).
  double least = 1e300;
  int least_face = -1;
  bool failed = false;
  for (int j = 0; j < 6; ++j) {
    const std::vector<std::size_t>& f = face[static_cast<std::size_t>(j)];
    if (f.size() < kMinCornerPointsLarge || !frontal[j]) continue;
    const int k = j / 2, u = (k + 1) % 3, w = (k + 2) % 3;
    if (!(size[u] > 0 && size[w] > 0)) continue;
    // A face of fewer points gets corners twice as wide: they still lie in an
    // L's notch or beyond a triangle's hypotenuse, no longer outside a disc.
    const double corner_side = f.size() >= kMinCornerPoints ? kCorner : 2 * kCorner;
    const double cu = corner_side * size[u], cw = corner_side * size[w];
    std::size_t corner[4] = {0, 0, 0, 0};
    for (const std::size_t i : f) {
      const Vec3& q = local[i];
      const int a = q[u] < lo[u] + cu ? 0 : q[u] > hi[u] - cu ? 1 : -1;
      const int b = q[w] < lo[w] + cw ? 0 : q[w] > hi[w] - cw ? 1 : -1;
      if (a >= 0 && b >= 0) ++corner[2 * a + b];
    }
    const double share = corner_side * corner_side * static_cast<double>(f.size());
    for (const std::size_t c : corner) {
      const double ratio = static_cast<double>(c) / share;
      if (ratio < least) least = ratio, least_face = j;
      // At least one point, and kMinCornerRatio of the share: an empty corner
      // of a rectangle's face has odds exp(-share) < 0.12% at 300 points.
      if (static_cast<double>(c) < std::max(1.0, kMinCornerRatio * share)) failed = true;
    }
  }
  out.corner_ratio = least_face < 0 ? 0 : least;
  if (failed) {
    out.box_like = false;
    out.reason = "not completed: not a box (a corner of the face normal to " +
                 face_name(least_face / 2, least_face % 2) + " holds " +
                 percent(least) + " of a rectangle's share of its points, " + percent(kMinCornerRatio) +
                 " needed: a box's face fills its rectangle to every corner)";
    return out;
  }

  // The hidden faces: those the viewpoint is behind. Each is sampled as a grid
  // at the seen faces' spacing, when its plane and its sides are known and
  // the box has depth across it.
  double spacing = 0;
  {
    std::size_t most = 0;
    for (int j = 0; j < 6; ++j) {
      const std::size_t c = face[static_cast<std::size_t>(j)].size();
      const int k = j / 2;
      const double area = size[(k + 1) % 3] * size[(k + 2) % 3];
      if (c > most && area > 0) most = c, spacing = std::sqrt(area / static_cast<double>(c));
    }
  }
  spacing = std::min(std::max(spacing, 0.5e-3), 5e-3);
  struct Hidden {
    int k, side;
  };
  std::vector<Hidden> hidden;
  std::string no_depth, no_sides, occupied;  // the hidden faces left out, as "-axis 1, +axis 2"
  const auto add = [](std::string& list, const std::string& item) { list += (list.empty() ? "" : ", ") + item; };
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, w = (k + 2) % 3;
    for (int side = 1; side >= 0; --side) {
      const double plane = side ? hi[k] : lo[k];
      if ((side ? eye[k] - plane : plane - eye[k]) > 0) continue;  // seen from here
      {
        // Edge-on (the viewpoint within kEdgeOnDeg of its plane, as a camera
        // just above a box's top sees it): neither seen nor hidden; a plane
        // fitted a degree off would put the camera on either side of it.
        Vec3 centre = (lo + hi) / 2;
        centre[k] = plane;
        if (std::abs(eye[k] - plane) < std::sin(kEdgeOnDeg * kPi / 180) * (eye - centre).norm()) continue;
      }
      if (!known[k][0] || !known[k][1] || size[k] < 2 * tol) {
        add(no_depth, face_name(k, side));
      } else if (!known[u][0] || !known[u][1] || !known[w][0] || !known[w][1]) {
        add(no_sides, face_name(k, side));
      } else {
        // Points on it, away from its edges (where the seen faces meet it):
        // the cloud is not one view, and the face is not hidden.
        const double iu = std::min(2 * tol, 0.25 * size[u]), iw = std::min(2 * tol, 0.25 * size[w]);
        std::size_t on = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const Vec3& q = local[i];
          on += std::abs(q[k] - plane) <= tol && q[u] > lo[u] + iu && q[u] < hi[u] - iu && q[w] > lo[w] + iw &&
                        q[w] < hi[w] - iw
                    ? 1u
                    : 0u;
        }
        if (on >= kMinPoints) {
          add(occupied, face_name(k, side));
        } else {
          hidden.push_back({k, side});
        }
      }
    }
  }
  std::string skipped;
  if (!no_depth.empty()) skipped = "no seen face shows the depth behind the face opposite " + no_depth;
  if (!no_sides.empty()) {
    skipped += (skipped.empty() ? "" : "; ") + std::string("the sides of the hidden faces ") + no_sides + " are not seen";
  }
  if (!occupied.empty()) {
    // Not one view (a merged or a full cloud): nothing is hidden.
    out.reason = "not completed: a " + fitted + " box, but the faces " + occupied +
                 ", behind it from the viewpoint, hold points: the cloud is not one view";
    return out;
  }
  const auto steps = [spacing](double extent) {
    return static_cast<std::size_t>(std::max(1.0, std::round(extent / spacing)));
  };
  std::size_t added = 0;
  for (const Hidden& h : hidden) added += (steps(size[(h.k + 1) % 3]) + 1) * (steps(size[(h.k + 2) % 3]) + 1);
  if (hidden.empty()) {
    out.reason = "not completed: a " + fitted + " box, but no hidden face can be placed" +
                 (skipped.empty() ? std::string() : " (" + skipped + ")");
    return out;
  }
  if (o.capacity != 0 && n + added > o.capacity) {
    out.reason = "not completed: the " + std::to_string(added) + " points of the hidden faces would exceed the capacity of " +
                 std::to_string(o.capacity) + " (" + std::to_string(n) + " points already)";
    return out;
  }
  obj.xyz.reserve(3 * (n + added));
  obj.normals.reserve(3 * (n + added));
  const Eigen::Matrix3d Rt = R.transpose();
  for (const Hidden& h : hidden) {
    const int u = (h.k + 1) % 3, w = (h.k + 2) % 3;
    const std::size_t nu = steps(size[u]), nw = steps(size[w]);
    Vec3 m = Vec3::Zero();
    m[h.k] = h.side ? 1 : -1;
    const Vec3 mw = Rt * m;
    for (std::size_t a = 0; a <= nu; ++a) {
      for (std::size_t b = 0; b <= nw; ++b) {
        Vec3 q;
        q[h.k] = h.side ? hi[h.k] : lo[h.k];
        q[u] = lo[u] + size[u] * static_cast<double>(a) / static_cast<double>(nu);
        q[w] = lo[w] + size[w] * static_cast<double>(b) / static_cast<double>(nw);
        const Vec3 pw = Rt * q;
        obj.xyz.insert(obj.xyz.end(), {pw[0], pw[1], pw[2]});
        obj.normals.insert(obj.normals.end(), {mw[0], mw[1], mw[2]});
      }
    }
  }
  obj.count = n + added;
  out.completed = true;
  out.added = added;
  out.faces_added = static_cast<int>(hidden.size());
  out.spacing_m = spacing;
  out.reason = "a " + fitted + " box seen from one side: its " + std::to_string(out.faces_added) + " hidden face" +
               (out.faces_added == 1 ? "" : "s") + " added, +" + std::to_string(added) + " points " + mm(spacing) +
               " mm apart (" + percent(out.normal_fraction) + " of the normals on the box axes)" +
               (skipped.empty() ? std::string() : "; " + skipped);
  return out;
}

}  // namespace hostio
}  // namespace slicegrasp
