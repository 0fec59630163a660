// slicegrasp/complete.hpp — completing a single depth view of a box, with no heap.
//
// Why it exists: one depth view sees at most three faces of a box, and the
// fingers close on the hidden side, where the cloud has no points, so no grasp
// of such a scan is force closure (a 60 x 40 x 100 mm box seen from a corner:
// 162 candidates with both fingers touching, none force closure). From one
// view the seen faces fix the box: their planes and, across each, the depth
// behind it that the faces at right angles to it show. analyse_box_scan()
// fits that box and decides which faces are hidden; write_box_faces() samples
// them as a grid of points with outward normals, which the caller appends to
// the cloud before planning (shape primitives for grasping: Miller et al.,
// ICRA 2003; completing the unseen side of a single view: Bohg et al., "Mind
// the gap", ICRA 2011, there by mirroring, which a face seen at a grazing
// angle, with few points, cannot do). The host's `plan --viewpoint` calls
// these through host_tools/complete.hpp; an on-board caller calls them
// directly, with the workspace of BoxCompletionStorage.
//
// The method (the tests and their thresholds are measured in docs/scan.md):
//   * the box frame: the first axis is the normal of the face that most
//     normals agree on (within `angle_tol_deg`), fitted to that face's points
//     (the least principal direction, fitted twice, the second time without
//     the points farther than 1.5 surface_tol from the first plane); the
//     second, the normal of a second face fitted so, among the normals at
//     right angles to the first, unless the smallest-area rectangle holding
//     the points projected along the first is more than 2% smaller than the
//     one it gives (a thin square plate's rim, or a face seen at a grazing
//     angle, fits 18-29 degrees off): then that rectangle's side (0.5-degree
//     steps over 90 degrees, then 0.01-degree steps around the best). These
//     steps read a stride sample of at most `sample capacity` points;
//   * box-like: at least `min_normal_fraction` of the normals lie within
//     `angle_tol_deg` of a box axis, and at least `min_surface_fraction` of
//     the points within the surface tolerance of a face of the points'
//     bounding box (1% and 99% quantiles) in that frame (tolerance:
//     surface_tol, or 2% of the longest extent if larger). A box's seen faces
//     fill their rectangles to every corner, a cylinder's cap, a wedge's
//     triangle and an L's notch do not: each of the four corner squares of
//     each face seen within 85 degrees of face-on, of 100 points or more,
//     must hold a point and 25% of a uniform rectangle's share of the face's
//     points (squares of 15% of each side for a face of 300 points or more,
//     30% below);
//   * the planes: a seen face's (50 points or more) is the median of its
//     points along its axis; a side no face shows is the farthest extent
//     (0.5% quantile) of the faces at right angles to it, of those seen within
//     85 degrees of face-on (median incidence);
//   * a face whose plane passes within 5 degrees of the viewpoint is edge-on,
//     neither seen nor hidden;
//   * a hidden face (the viewpoint behind its plane) is sampled when both
//     planes across it and its four sides are known: a box seen face-on shows
//     no depth and gets nothing. When a face behind the box holds 50 points or
//     more away from its edges, the cloud is not one view (a merged or a
//     whole-object cloud) and nothing is added;
//   * the grid's spacing is that of the seen face with the most points
//     (sqrt(area / points)), clamped to 0.5-5 mm; a face of extents a x b
//     gets (round(a / s) + 1) x (round(b / s) + 1) points (at least 2 x 2).
//
// Faces are numbered j = 2k + side: normal to box axis k (0..2), on its
// negative (side 0) or positive (side 1) end. Face bit masks use bit j.
//
// Units: metres; degrees where a name says so. Frames: the cloud's frame (the
// viewpoint and every output point too); the box frame's axes are the rows of
// BoxCompletion::axes (unit, right-handed), so a box-frame point is
// axes * p. Deterministic: the same cloud and workspace size give the same
// bits on every run.
//
// No heap, no exceptions, no RTTI. Cost: O(512 x sample) for the frame's
// votes, O(281 x 4 x sample) for the outline's rectangle search, plus O(n)
// per quantile (std::nth_element), about 40 passes over the cloud. Measured
// (slicegrasp_bench --only complete, docs/benchmarks.md): 4.1-4.4 ms for a
// 2,000-point view with a 500-point sample, 89-109 ms for 10,000 points
// with all of them sampled, on the x86-64 host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "slicegrasp/types.hpp"

namespace slicegrasp {

/// The box tests' thresholds (see the file comment).
struct BoxCompletionParams {
  Real angle_tol_deg = Real(25);         ///< (0, 45): a normal this close to an axis belongs to it
  Real min_normal_fraction = Real(0.7);  ///< (0, 1]
  Real surface_tol = Real(0.002);        ///< metres, finite, > 0; the tolerance is max(this, 2% of the longest extent)
  Real min_surface_fraction = Real(0.9); ///< (0, 1]

  /// kOk when every field is in its range, kInvalidArgument otherwise (NaN too).
  Status validate() const noexcept;
};

/// What analyse_box_scan() decided. Values are stable: never renumber.
enum class BoxVerdict : std::uint8_t {
  kTooFewPoints = 0,  ///< fewer than kBoxMinPoints points: not tested
  kNotBox = 1,        ///< the normal or the surface fraction is below its threshold
  kCornerEmpty = 2,   ///< box-like by both fractions, but a frontal face leaves a corner empty
  kNotOneView = 3,    ///< a face behind the box holds points (`occupied`): nothing is hidden
  kNoHiddenFace = 4,  ///< a box, but no hidden face has its depth and sides known
  kComplete = 5,      ///< a box with hidden faces to sample (`hidden`, `points_to_add`)
};

/// Stable name of a verdict ("too few points", "not a box", ...).
const char* to_string(BoxVerdict v) noexcept;

/// Fewest points analyse_box_scan() tests.
constexpr std::size_t kBoxMinPoints = 50;

/// The largest distance along an axis (metres) of a point or the viewpoint
/// from the cloud's first point that analyse_box_scan() accepts: 1,000 km,
/// far beyond any depth sensor's range. The analysis works in coordinates
/// relative to that first point, so a cloud in a map frame (UTM northings
/// are some 5,000 km) is fitted as one near the origin is (in double; a
/// float coordinate of 5,000 km is already 0.5 m coarse). The fits sum
/// squared relative coordinates over the sample; far beyond this bound
/// (about 1e150 m in double, 1e17 m in float) the sums could overflow to inf
/// and the frame to NaN.
constexpr Real kBoxMaxExtent = Real(1e6);

/// The fitted box and the tests' values. Fields after `surface_fraction` are
/// set only from the verdict named in their comment on.
struct BoxCompletion {
  BoxVerdict verdict = BoxVerdict::kTooFewPoints;
  bool box_like = false;        ///< kNoHiddenFace, kNotOneView or kComplete
  Mat3 axes = Mat3::Identity(); ///< box axes as rows (unit, right-handed), cloud frame; from kNotBox on
  Vec3 extent_lo = Vec3::Zero(), extent_hi = Vec3::Zero();  ///< the points' 1% / 99% quantiles along the axes, m; from kNotBox on
  Real normal_fraction = Real(0);   ///< of the normals within angle_tol_deg of an axis; from kNotBox on
  Real surface_fraction = Real(0);  ///< of the points within the tolerance of a face; from kNotBox on
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< the fitted box's planes along the axes, m; from kCornerEmpty on
  /// The least, over the corner squares of the frontal seen faces of 100
  /// points or more, of the points in the square over a uniform rectangle's
  /// share (0.25 needed); 0 when no face was tested. From kCornerEmpty on.
  Real corner_ratio = Real(0);
  int corner_face = -1;            ///< the face j of that least ratio, -1 when none; from kCornerEmpty on
  std::uint8_t hidden = 0;         ///< faces to sample (bit j); kComplete
  std::uint8_t occupied = 0;       ///< hidden-side faces that hold points; kNotOneView
  std::uint8_t no_depth = 0;       ///< hidden faces left out: the depth across them is not seen; from kNoHiddenFace on
  std::uint8_t no_sides = 0;       ///< hidden faces left out: their four sides are not all seen; from kNoHiddenFace on
  int faces_added = 0;             ///< faces in `hidden`, 0..6; kComplete
  Real spacing = Real(0);          ///< metres, of the hidden faces' grid (0.5-5 mm); kComplete
  /// Points write_box_faces() writes; kComplete. SIZE_MAX when a face would
  /// need more than 10^6 steps along a side (a cloud far larger than its
  /// spacing) or the count does not fit size_t (32 bits on a Cortex-M).
  std::size_t points_to_add = 0;
};

/// The analysis's scratch memory, caller-owned (BoxCompletionStorage holds one).
/// `values` and `labels` need one entry per point of the cloud;
/// `sample_points` and `sample_normals` fix the sample size (the same size for
/// both; at least kBoxMinPoints) and `sample_values` needs two entries per
/// sample point.
struct BoxCompletionWorkspace {
  Span<Real> values;
  Span<std::uint8_t> labels;
  Span<Vec3> sample_points;
  Span<Vec3> sample_normals;
  Span<Real> sample_values;
};

/// Static storage for clouds of up to MaxPoints points, with a stride sample
/// of MaxSample points for the frame's votes (the host uses 20,000). Bytes:
/// 9 (Real = double; 5 with float) per point plus 64 (32) per sample point.
template <std::size_t MaxPoints, std::size_t MaxSample = 20000>
struct BoxCompletionStorage {
  static_assert(MaxSample >= kBoxMinPoints, "the sample must hold kBoxMinPoints points");
  Real values[MaxPoints];
  std::uint8_t labels[MaxPoints];
  Vec3 sample_points[MaxSample];
  Vec3 sample_normals[MaxSample];
  Real sample_values[2 * MaxSample];

  BoxCompletionWorkspace workspace() noexcept {
    return {Span<Real>(values), Span<std::uint8_t>(labels), Span<Vec3>(sample_points),
            Span<Vec3>(sample_normals), Span<Real>(sample_values)};
  }
};

/// Decides whether `cloud` is one view of a box seen from `viewpoint` (cloud
/// frame, metres) and fits it (see the file comment); writes *out.
/// Preconditions: cloud holds one normal per point, oriented toward the
/// viewpoint (estimate_normals() with a viewpoint does so); its stride >= 3;
/// the object lies wholly in view: a view cut by the image's border looks
/// like a shorter box, which this fits and completes (the caller, who has
/// the image, checks the border first, as the host's plan does).
/// Returns kInvalidArgument for params out of range, no normals, a
/// non-finite viewpoint, point or normal, a point or the viewpoint farther
/// than kBoxMaxExtent along an axis from the first point, a null out, or
/// workspace spans of mismatched sizes; kCapacityExceeded when the cloud has more points than
/// `values` or `labels` hold, or the sample spans hold fewer than
/// kBoxMinPoints; kOk otherwise, with the decision in out->verdict.
Status analyse_box_scan(const PointSet& cloud, const Vec3& viewpoint, const BoxCompletionParams& params,
                        const BoxCompletionWorkspace& workspace, BoxCompletion* out) noexcept;

/// Writes the hidden faces' grid of a kComplete analysis: points_to_add
/// points to xyz (x y z interleaved, stride 3, metres, cloud frame) and their
/// outward unit normals to normals (same layout), in face order (k = 0..2, the
/// + face of each axis before the - one), `capacity` points at most each.
/// Returns kInvalidArgument when the verdict is not kComplete or a pointer is
/// null, kCapacityExceeded (nothing written) when points_to_add > capacity.
Status write_box_faces(const BoxCompletion& box, Real* xyz, Real* normals, std::size_t capacity) noexcept;

}  // namespace slicegrasp
