// host_tools/complete.hpp — completing a single-view scan of a box.
//
// One depth view sees at most three faces of a box; the fingers close on the
// hidden side, where the cloud has no points, so no grasp of such a scan is
// force closure (a 60 x 40 x 100 mm box seen from a corner: 162 candidates
// with both fingers touching, none force closure). From one view the seen
// faces fix the box: their planes, and, across each, the depth behind it that
// the faces at right angles to it show. complete_box_scan() fits that box and
// samples its hidden faces (shape primitives for grasping: Miller et al.,
// ICRA 2003; completing the unseen side of a single view: Bohg et al.,
// "Mind the gap", ICRA 2011, there by mirroring, which a face seen at a
// grazing angle, with few points, cannot do).
//
//   * the box frame: the first axis is the normal of the face that most
//     normals agree on (within `angle_tol_deg`), fitted to that face's points;
//     the second, the normal of a second face fitted so, among the normals at
//     right angles to the first, unless the smallest-area rectangle holding
//     the points projected along the first is more than 2% smaller than the
//     one it gives (a box's outline seen along a face normal is a rectangle;
//     a thin square plate's rim, or a face seen at a grazing angle, fits
//     18-29 degrees off): then that rectangle's side;
//   * box-like: at least `min_normal_fraction` of the normals lie within
//     `angle_tol_deg` of a box axis, and at least `min_surface_fraction` of
//     the points within the surface tolerance of a face of the points'
//     bounding box (1% and 99% quantiles) in that frame (tolerance:
//     surface_tol_m, or 2% of the longest extent if larger). A sphere's scan
//     fails both (host.scan.complete: 26% / 21%), a cylinder's from the side
//     too (56% / 52%); from above, its cap dominates and passes them, as do
//     a wedge's and an L-shaped prism's sides. A box's faces fill their
//     rectangles to every corner and those do not: each of the four corner
//     squares of each face seen within 85 degrees of face-on must hold a
//     point and 25% of a uniform rectangle's share of the face's points
//     (squares of 15% of each side for a face of 300 points or more, 30% from
//     100 to 300; boxes: 0.44-0.78 of the share; caps, a wedge's triangle,
//     an L's notch: 0-0.03);
//   * the planes: a seen face's is the median of its points along its axis;
//     a side no face shows is the farthest extent (0.5% quantile) of the
//     faces at right angles to it, of those seen within 85 degrees of face-on
//     (median incidence): a face seen at a more grazing angle shows only its
//     near part, its far points thinning out before its edge;
//   * a face whose plane passes within 5 degrees of the viewpoint is
//     edge-on, neither seen nor hidden;
//   * a hidden face (the viewpoint behind its plane) is sampled as a grid at
//     the seen faces' spacing (0.5 to 5 mm), with its outward normal, when
//     both planes across it and its four sides are known: a box seen face-on
//     shows no depth and is left as it is. When a face behind the box holds
//     points (50 or more, away from its edges), the cloud is not one view (a
//     merged or a whole-object cloud) and nothing is added.
// Units: metres; frames: the cloud's frame (viewpoint too). obj must be a
// point cloud with one normal per point, oriented toward the viewpoint (as
// estimate_cloud_normals() writes them). Host code: heap and exceptions;
// deterministic.
#pragma once

#include <cstddef>
#include <string>

#include "mesh_io.hpp"

namespace slicegrasp {
namespace hostio {

struct BoxCompletionOptions {
  double angle_tol_deg = 25;          ///< (0, 45): a normal this close to an axis belongs to it
  double min_normal_fraction = 0.7;   ///< (0, 1]
  double surface_tol_m = 0.002;       ///< > 0; the tolerance is max(this, 2% of the longest extent)
  double min_surface_fraction = 0.9;  ///< (0, 1]
  /// Most points obj may hold after completion (the planner's capacity); 0 = no limit.
  /// When the hidden faces' points would exceed it, nothing is added (reason says so).
  std::size_t capacity = 0;
};

struct BoxCompletion {
  bool box_like = false;
  bool completed = false;      ///< points were added
  std::string reason;          ///< one sentence: what was done, or why not
  double axes[3][3] = {};      ///< box axes (rows, unit, right-handed), cloud frame
  double lo[3] = {}, hi[3] = {};  ///< the points' extents along each axis, m
  double normal_fraction = 0;  ///< of the normals within angle_tol_deg of an axis
  double surface_fraction = 0; ///< of the points within the tolerance of a box face
  /// The least, over the corner squares of the frontal seen faces of 100
  /// points or more, of the points in the square over a uniform rectangle's
  /// share (see the file comment; 0.25 needed); 0 when no face was tested.
  double corner_ratio = 0;
  int faces_added = 0;         ///< hidden faces sampled, 0..6 (4 when the viewpoint lies between two planes)
  double spacing_m = 0;        ///< of their grid
  std::size_t added = 0;       ///< points appended to obj
};

/// Samples the hidden faces of a box scan (see the file comment), appending
/// points and normals to obj (obj.count grows by `added`); leaves obj
/// unchanged when the cloud is not box-like or no hidden face can be placed. Throws std::invalid_argument for options out of range or an
/// obj without one normal per point; fewer than 50 points are not box-like.
BoxCompletion complete_box_scan(LoadedPoints& obj, const double viewpoint[3],
                                const BoxCompletionOptions& options = {});

}  // namespace hostio
}  // namespace slicegrasp
