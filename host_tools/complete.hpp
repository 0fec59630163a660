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
// The method, its thresholds and its limits are those of the core's
// analyse_box_scan() and write_box_faces() (slicegrasp/complete.hpp), which
// this calls with a 20,000-point sample; this adds the options' exceptions,
// the planner's capacity and the one-sentence reason the command line prints.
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
/// unchanged when the cloud is not box-like, no hidden face can be placed, or
/// obj is an organized cloud with returns on its image's border
/// (LoadedPoints::image_border_points: the object may extend beyond the view).
/// Throws std::invalid_argument for options out of range or an obj without
/// one normal per point, and LoadError (naming obj.path) for a point, normal
/// or viewpoint the core refuses (not finite, or farther than kBoxMaxExtent
/// from the first point); fewer than 50 points are not box-like.
BoxCompletion complete_box_scan(LoadedPoints& obj, const double viewpoint[3],
                                const BoxCompletionOptions& options = {});

}  // namespace hostio
}  // namespace slicegrasp
