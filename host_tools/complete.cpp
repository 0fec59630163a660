// host_tools/complete.cpp — see complete.hpp: the core's box completion
// (slicegrasp/complete.hpp) with the command line's reasons and limits.
#include "complete.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "slicegrasp/complete.hpp"

namespace slicegrasp {
namespace hostio {
namespace {

// The frame's votes and the rectangle search read at most this many points
// (a stride through the cloud), so a 2,000,000-point cloud costs what
// 20,000 do.
constexpr std::size_t kSampled = 20000;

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

// The faces of a bit mask in the core's order (k = 0..2, the + face first), as "-axis 1, +axis 2".
std::string face_list(unsigned mask) {
  std::string list;
  for (int k = 0; k < 3; ++k) {
    for (int side = 1; side >= 0; --side) {
      if (mask & (1u << (2 * k + side))) list += (list.empty() ? "" : ", ") + face_name(k, side);
    }
  }
  return list;
}

// "(x, y, z)" in metres, as the messages print a position.
std::string position(const double* v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", v[0], v[1], v[2]);
  return b;
}

// What analyse_box_scan() refused, naming the point, normal or viewpoint at
// fault and which of its checks failed (see slicegrasp/complete.hpp).
std::string input_problem(const LoadedPoints& obj, const double viewpoint[3], Status s) {
  const auto finite = [](const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); };
  const double* first = obj.xyz.data();
  // How far v lies from the first point along the farthest axis, metres.
  const auto reach = [&](const double* v) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(v[k] - first[k]));
    return d;
  };
  const std::string beyond = " km from the cloud's first point " + position(first) + " along an axis, more than the " +
                             fixed1(kBoxMaxExtent / 1000) + " km the box completion takes (--complete off plans the view as seen)";
  if (!finite(viewpoint)) return "the viewpoint " + position(viewpoint) + " is not finite";
  for (std::size_t i = 0; i < obj.count; ++i) {
    const std::string point = "point " + std::to_string(i) + " of the prepared cloud (0-based) " + position(first + 3 * i);
    if (!finite(first + 3 * i)) return point + " is not finite";
    if (!finite(obj.normals.data() + 3 * i)) return point + ": its normal is not finite";
  }
  if (obj.count > 0 && !(reach(viewpoint) <= kBoxMaxExtent)) {
    return "the viewpoint " + position(viewpoint) + " lies " + fixed1(reach(viewpoint) / 1000) + beyond;
  }
  for (std::size_t i = 0; i < obj.count; ++i) {
    const double* p = first + 3 * i;
    if (!(reach(p) <= kBoxMaxExtent)) {
      return "point " + std::to_string(i) + " of the prepared cloud (0-based) " + position(p) + " lies " +
             fixed1(reach(p) / 1000) + beyond;
    }
  }
  return to_string(s);
}

}  // namespace

BoxCompletion complete_box_scan(LoadedPoints& obj, const double viewpoint[3], const BoxCompletionOptions& o) {
  BoxCompletionParams params;
  params.angle_tol_deg = o.angle_tol_deg;
  params.min_normal_fraction = o.min_normal_fraction;
  params.surface_tol = o.surface_tol_m;
  params.min_surface_fraction = o.min_surface_fraction;
  if (!ok(params.validate())) throw std::invalid_argument("box completion: an option is out of range (complete.hpp)");
  const std::size_t n = obj.count;
  if (obj.xyz.size() != 3 * n || obj.normals.size() != 3 * n) {
    throw std::invalid_argument("box completion: needs one normal per point (" + std::to_string(n) + " points, " +
                                std::to_string(obj.normals.size() / 3) + " normals)");
  }
  BoxCompletion out;
  if (n < kBoxMinPoints) {
    out.reason = "not completed: " + std::to_string(n) + (n == 1 ? " point" : " points") + ", fewer than " +
                 std::to_string(kBoxMinPoints);
    return out;
  }
  PointSet cloud;
  cloud.xyz = obj.xyz.data();
  cloud.normals = obj.normals.data();
  cloud.count = n;
  const std::size_t sample = std::min(n, kSampled);
  std::vector<Real> values(n), sample_values(2 * sample);
  std::vector<std::uint8_t> labels(n);
  std::vector<Vec3> sample_points(sample), sample_normals(sample);
  const BoxCompletionWorkspace ws{{values.data(), n},
                                  {labels.data(), n},
                                  {sample_points.data(), sample},
                                  {sample_normals.data(), sample},
                                  {sample_values.data(), 2 * sample}};
  slicegrasp::BoxCompletion box;
  const Status s = analyse_box_scan(cloud, Vec3(viewpoint[0], viewpoint[1], viewpoint[2]), params, ws, &box);
  // A property of the file (and the viewpoint given for it): a LoadError,
  // which a batch records against this file and goes on.
  if (!ok(s)) throw LoadError(obj.path, "box completion: " + input_problem(obj, viewpoint, s));
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) out.axes[k][j] = box.axes(k, j);
    out.lo[k] = box.lo[k];
    out.hi[k] = box.hi[k];
  }
  out.box_like = box.box_like;
  out.normal_fraction = box.normal_fraction;
  out.surface_fraction = box.surface_fraction;
  out.corner_ratio = box.corner_ratio;
  const std::string fitted = box_size(box.hi - box.lo);
  std::string skipped;
  if (box.no_depth != 0) skipped = "no seen face shows the depth behind the face opposite " + face_list(box.no_depth);
  if (box.no_sides != 0) {
    skipped += (skipped.empty() ? "" : "; ") + std::string("the sides of the hidden faces ") +
               face_list(box.no_sides) + " are not seen";
  }
  switch (box.verdict) {
    case BoxVerdict::kTooFewPoints:  // n >= kBoxMinPoints here
    case BoxVerdict::kNotBox:
      out.reason = "not completed: not a box (" + percent(out.normal_fraction) + " of the normals within " +
                   fixed1(o.angle_tol_deg) + " deg of a box axis, " + percent(o.min_normal_fraction) +
                   " needed; " + percent(out.surface_fraction) + " of the points on the faces of its " +
                   box_size(box.extent_hi - box.extent_lo) + " bounding box, " + percent(o.min_surface_fraction) +
                   " needed)";
      return out;
    case BoxVerdict::kCornerEmpty:
      out.reason = "not completed: not a box (a corner of the face normal to " +
                   face_name(box.corner_face / 2, box.corner_face % 2) + " holds " + percent(box.corner_ratio) +
                   " of a rectangle's share of its points, " + percent(0.25) +
                   " needed: a box's face fills its rectangle to every corner)";
      return out;
    case BoxVerdict::kNotOneView:
      out.reason = "not completed: a " + fitted + " box, but the faces " + face_list(box.occupied) +
                   ", behind it from the viewpoint, hold points: the cloud is not one view";
      return out;
    case BoxVerdict::kNoHiddenFace:
      out.reason = "not completed: a " + fitted + " box, but no hidden face can be placed" +
                   (skipped.empty() ? std::string() : " (" + skipped + ")");
      return out;
    case BoxVerdict::kComplete:
      break;
  }
  if (obj.image_border_points > 0) {
    // A bar running out of the image is box-like in view: completing it
    // would make a shorter box (200 mm seen as 145 mm), and the grasp plan
    // on it reaches for the wrong ends.
    out.reason = "not completed: a " + fitted + " box in view, but " + std::to_string(obj.image_border_points) +
                 " of the sensor's returns lie on the border of its " + std::to_string(obj.image_width) + " x " +
                 std::to_string(obj.image_height) + " image: the object may extend beyond the view";
    return out;
  }
  const std::size_t added = box.points_to_add;
  if (o.capacity != 0 && (added > o.capacity || n > o.capacity - added)) {
    out.reason = "not completed: the " + std::to_string(added) + " points of the hidden faces would exceed the capacity of " +
                 std::to_string(o.capacity) + " (" + std::to_string(n) + " points already)";
    return out;
  }
  if (added > (obj.xyz.max_size() / 3) - n) {
    out.reason = "not completed: the hidden faces would need more points than this host can hold";
    return out;
  }
  obj.xyz.resize(3 * (n + added));
  obj.normals.resize(3 * (n + added));
  const Status w = write_box_faces(box, obj.xyz.data() + 3 * n, obj.normals.data() + 3 * n, added);
  if (!ok(w)) throw std::logic_error(std::string("box completion: writing the faces: ") + to_string(w));
  obj.count = n + added;
  out.completed = true;
  out.added = added;
  out.faces_added = box.faces_added;
  out.spacing_m = box.spacing;
  out.reason = "a " + fitted + " box seen from one side: its " + std::to_string(out.faces_added) + " hidden face" +
               (out.faces_added == 1 ? "" : "s") + " added, +" + std::to_string(added) + " points " + mm(box.spacing) +
               " mm apart (" + percent(out.normal_fraction) + " of the normals on the box axes)" +
               (skipped.empty() ? std::string() : "; " + skipped);
  return out;
}

}  // namespace hostio
}  // namespace slicegrasp
