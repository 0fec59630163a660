// slicegrasp/pca.hpp — principal frame and the paper's four object classes.
//
// Why it exists: section III-A aligns the gripper with the object by PCA of the
// vertices, and the class decides how the grasp pool is sampled.
//
// Frame: the principal frame has its origin at the centroid of the points and
// columns e1, e2, e3 of `axes` along the eigenvectors of the covariance with
// eigenvalues l1 >= l2 >= l3 (m^2), unless box_aligned (below). Each axis'
// sign is fixed so that its largest-magnitude component is positive (e1, e2)
// and e3 = e1 x e2, so the frame is right-handed and deterministic.
//
// Ambiguous axes: where eigenvalues are within ambiguity_ratio r (0.8) of each
// other, their eigenvectors are set by sampling noise, not by the shape: a
// cube's or a square bar's PCA axes point anywhere in their span, and the
// samplers, which approach along the axes at fixed angles, then meet its faces
// obliquely (a 20 mm cube pinched at random axes found 0-4 of about 100
// grasps) and its extents are overstated (up to sqrt(3) times: a 28 mm cube
// could measure 48 mm and stop being 3-D small). The spans: e1, e2 when
// l2 >= r l1 (turned about e3); e2, e3 when l3 >= r l2 (about e1); all three
// when l3 >= r^2 l1, since noise splits a cube's three unevenly (0.89 and
// 0.99 at 3,000 points; r = 0.9 left 9 % of 1,000-point cubes and 39 % of
// 500-point ones oblique, r = 0.8 none of 2,000 random rotations down to 500
// points). Within the span the frame is turned to the orientation of the
// smallest bounding box, and kept only when the span's box, measured on every
// point (the product of its extents' ratios), is at least box_align_gain
// (2 %) smaller than the PCA one: a box's faces, while a round object (sphere,
// cylinder, disc, whose box hardly changes as it turns) keeps its PCA axes,
// and an object whose PCA axes already are its box's changes nothing. The
// search turns about one axis at a time (34 areas: the PCA one, a 5-degree
// grid over [-40, 45] degrees and grids of 1 and 0.2 degrees about the best,
// over at most 512 of the points, every ceil(n / 512)-th); over all three it
// repeats the three axes while the box shrinks by more than 0.1 %, at most 4
// rounds. It is a local search: it reaches the faces of the cubes, bars and
// plates tested (tests/test_pca.cpp), not the smallest box of every shape.
// Turned columns are ordered by their variance, largest first, and get the
// signs above; `eigenvalues` stay the covariance's, and box_aligned says the
// axes were turned. Cost: O(n), two passes over every point plus at most
// 4 x 3 x 34 passes over 512 points.
//
// Classes (ratios of eigenvalues, i.e. of variances; the square roots are the
// ratios of standard deviations):
//   elongation = l1 / l2, flatness = l2 / l3 (infinite when l3 = 0).
//   3-D small when the largest extent is below small_extent_ratio * proximal
//         link length: too small to wrap, grasped with the fingertips whatever
//         its shape (a 30 mm pen cap is elongated, but no finger wraps it);
//   1-D   otherwise when elongation >= elongation_ratio and elongation >=
//         flatness (bar, cylinder, bottle: l1 >> l2 >= l3);
//   2-D   otherwise when flatness >= flatness_ratio (plate, phone, book);
//   3-D large otherwise (sphere, cuboid: wrapped).
// Defaults: elongation_ratio = 3 (std-dev ratio 1.73; a 2:1:1 box is 1-D, a
// 1.5:1:1 box is 3-D), flatness_ratio = 3, small_extent_ratio = 0.8 (40 mm
// with the default gripper).
#pragma once

#include "slicegrasp/gripper.hpp"
#include "slicegrasp/types.hpp"

namespace slicegrasp {

enum class ObjectClass : std::uint8_t {
  k1D = 0,       ///< bar / cylinder
  k2D = 1,       ///< plate
  k3DLarge = 2,  ///< sphere / cuboid, wrapped
  k3DSmall = 3,  ///< small object, fingertip grasp
};

/// "1-D", "2-D", "3-D large", "3-D small".
const char* to_string(ObjectClass c) noexcept;

struct ClassifierParams {
  Real elongation_ratio = Real(3);
  Real flatness_ratio = Real(3);
  Real small_extent_ratio = Real(0.8);
  /// Align ambiguous axes with the smallest bounding box (see above).
  bool box_align = true;
  /// (0, 1]: two eigenvalues are ambiguous when the smaller is >= this times
  /// the larger, all three when l3 >= its square times l1 (1: only equal ones).
  Real ambiguity_ratio = Real(0.8);
  /// [0, 1): the turned frame is kept when its bounding box volume is at most
  /// (1 - gain) times the PCA frame's.
  Real box_align_gain = Real(0.02);
};

/// Everything the planner knows of the object's shape.
struct ObjectFrame {
  Vec3 centroid = Vec3::Zero();      ///< mean of the points, object frame, m
  Mat3 axes = Mat3::Identity();      ///< columns e1, e2, e3 (a rotation: e3 = e1 x e2)
  Vec3 eigenvalues = Vec3::Zero();   ///< l1 >= l2 >= l3 >= 0, m^2
  Vec3 extent_lo = Vec3::Zero();     ///< min of (p - centroid).e_i, m
  Vec3 extent_hi = Vec3::Zero();     ///< max of (p - centroid).e_i, m
  Real rho = Real(0);                ///< max |p - centroid|, m (bounding sphere)
  Real radius_about_e1 = Real(0);    ///< max distance of a point to the e1 axis line, m
  Real radius_about_e3 = Real(0);    ///< max distance of a point to the e3 axis line, m
  ObjectClass cls = ObjectClass::k3DLarge;
  bool box_aligned = false;          ///< ambiguous axes were turned to the smallest box
  std::size_t num_points = 0;

  Vec3 extent() const noexcept { return extent_hi - extent_lo; }
};

/// Sets f->centroid = centre and measures, along f->axes (kept), the points'
/// extents (extent_lo/hi), rho and radius_about_e1 / e3 about it: what
/// analyse_object() does about the mean. O(n), one pass, no allocation.
/// Preconditions: points.validate() is kOk and every point is finite (as
/// analyse_object() checks), centre finite, f->axes a rotation.
void measure_about(const PointSet& points, const Vec3& centre, ObjectFrame* f) noexcept;

/// Principal frame, extents and class of `points` (two passes, O(n), plus
/// the bounded box search when axes are ambiguous).
/// The centre of gravity is taken as the centroid of the points (uniform
/// density over the sampled surface); callers with a known CoG re-measure the
/// frame about it with measure_about() before generating the pool (the pool
/// places its start poses and pinch twins from the extents and radii).
/// Errors: kInvalidArgument (bad view, non-finite point or param, a ratio
/// <= 1 or small_extent_ratio <= 0, ambiguity_ratio outside (0, 1],
/// box_align_gain outside [0, 1), gripper.validate() fails, a normal that is
/// not finite or is zero when the set has normals, coordinates so large that
/// their covariance overflows: above about 1e150 m in double, 1e18 m in
/// float), kEmptyInput (no points),
/// kDegenerate (all points identical: a spread no larger than the rounding of
/// the coordinates, (64 eps max|x|)^2).
Status analyse_object(const PointSet& points, const GripperModel& gripper,
                      const ClassifierParams& params, ObjectFrame* out) noexcept;

}  // namespace slicegrasp
