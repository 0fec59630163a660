// host_tools/prepare.hpp — turning a loaded object into the points the
// planner should see: unit check, up-sampling of sparse meshes, voxel-grid
// down-sampling to the core's capacity, normals of normal-less clouds.
//
// Units: metres (the object is already scaled by the loader); frames: the
// file's frame. Every change is recorded as one sentence in
// LoadedPoints::notes, so the command line can say what it did.
//
// Heap and exceptions are used (host only). Deterministic: the same input and
// options give the same points, bit for bit (the up-sampler's random numbers
// come from a fixed-seed std::mt19937_64).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "mesh_io.hpp"
#include "slicegrasp/octree.hpp"

namespace slicegrasp {
namespace hostio {

enum class Upsample { kAuto, kOn, kOff };

/// Where a mesh's points get their normals. Only meshes (files with
/// triangles): a point cloud's own normals are always kept, also one read
/// through assimp (an OBJ of points with vn).
///
/// kFile: the file's own vertex normals (load_points() reads them from OBJ
/// vn, PLY nx ny nz and glTF NORMAL when every vertex has one). An
/// up-sampled point takes its triangle's normal, turned to the side its
/// corners' file normals point to. Without file normals, as kEstimate.
/// Where the faces close a surface (its edges traversed as often one way as
/// the other, its faces wound alike), they tell its outside, and the file's
/// normals there are checked against them: a vertex normal behind every face
/// around it (oriented as kFaces does) points inward; but on a surface most
/// of whose vertices are behind (a cavity's wall, which kFaces turns as a
/// solid, or a part turned in whole), the vertices ahead of every face are
/// the inward ones, unless it is the closed surface enclosing the most volume
/// and every surface is closed. A vertex on two surfaces or on an open one
/// is not judged. kFile keeps inward normals with a warning note. On an open
/// surface they are trusted as given, as a cloud's are.
///
/// kFaces: from the faces (an up-sampled point its triangle's normal, a
/// vertex the area-weighted mean of its faces'); the file's normals, if any,
/// are dropped. Each surface (faces joined across edges of exactly two
/// faces) is wound alike, turning faces that disagree with their
/// neighbours, then turned whole when the volume it encloses is negative
/// (so a cavity's wall, a surface inside another, is turned as a solid, its
/// normals into the material). A face on the same three points as an earlier one is left out. Only when
/// the oriented faces close every surface (each edge traversed as often one
/// way as the other), no two neighbours disagree, and every point is on a
/// face; else as kEstimate, with a note that says why (an open surface has
/// two sides, and its faces do not tell which is outside).
///
/// kAuto (the default): kFile when the file gives normals, else kFaces; and
/// kFaces, with a note, when any of the file's normals points inward (the
/// check of kFile) and the faces close the whole mesh (else kFaces would give
/// no normals at all, and kAuto keeps the file's with a warning). Costs the orientation
/// (two sorts, of the faces and of the edges) also for a mesh with file
/// normals: about 1 s on a 1,000,000-vertex mesh.
///
/// kEstimate: the points carry none (the file's are dropped), and the core
/// estimates a normal at each contact (PCA of the nearest points, turned
/// toward the link; slicing.hpp). PCA of a mesh's vertices fails where they
/// are spaced unevenly: on rings 5 mm apart with 0.5 mm between their
/// vertices, the nearest 12 lie on one ring, nearly on a line, and their
/// normal can point along the axis.
enum class MeshNormals { kAuto, kFile, kFaces, kEstimate };

struct PrepareOptions {
  /// Most points the planner takes (kMaxPoints); more are down-sampled with a
  /// voxel grid until they fit. 0 = no limit.
  std::size_t capacity = 0;
  /// Width of a finger link (FingerModel::link_width), m, > 0: the auto
  /// up-sampling threshold and, divided by 4, the default target spacing.
  double finger_width = 0.02;
  /// kAuto: up-sample a mesh whose vertex spacing (95th percentile of its
  /// triangle edge lengths) exceeds finger_width; kOn always (meshes), kOff never.
  Upsample upsample = Upsample::kAuto;
  /// Target spacing of the up-sampled points, m; 0 = finger_width / 4. It is
  /// widened when the samples would exceed half the capacity (kMaxUpsampled
  /// when capacity is 0).
  double spacing = 0;
  /// The user named the units (--units / --scale): the size check then only
  /// warns about objects that are implausible in those units.
  bool units_given = false;
  /// Normals of a mesh's points (up-sampled or not); see MeshNormals.
  MeshNormals mesh_normals = MeshNormals::kAuto;
  std::uint64_t seed = 20261213;
};

/// What prepare() did (also in notes).
struct PrepareReport {
  double longest_extent_m = 0;     ///< of the axis-aligned box before any change
  double vertex_spacing_m = 0;     ///< 95th-percentile triangle edge, 0 for clouds
  std::size_t upsampled_added = 0; ///< points sampled on the triangles
  double upsample_spacing_m = 0;
  std::size_t downsampled_from = 0;  ///< points before the voxel grid, 0 = not down-sampled
  double voxel_m = 0;
  bool unit_warning = false;
  /// How a mesh's faces were oriented, when their normals were used or
  /// asked for (MeshNormals::kFaces, or kAuto without file normals or with
  /// inward ones): triangles
  /// of nonzero area whose corners are distinct points, copies of an earlier
  /// face left out; surfaces (connected sets of faces joined across edges of
  /// exactly two faces); edges of one face only; pairs of neighbouring faces
  /// that disagree once the faces are wound from the first face of their
  /// surface (none on an orientable surface; how many on a non-orientable one
  /// depends on the walk); faces turned against
  /// their file's winding, and surfaces most of whose faces were; points on
  /// no face; edges of more than two faces (which join none); edges the
  /// oriented faces do not traverse equally both ways (the surface is not
  /// closed, and which side is outside is unknown).
  std::size_t faces = 0, surfaces = 0, open_edges = 0, conflicts = 0, copies = 0;
  std::size_t faces_turned = 0, inward_surfaces = 0, bare_points = 0, shared_edges = 0, unclosed_edges = 0;
  /// The points' normals came from the mesh's faces.
  bool face_normals = false;
  /// The points' normals are the mesh file's (kFile, or kAuto with file
  /// normals). Up-sampled triangles whose corners are not all points (and so
  /// have no file normals to follow), or whose corners' normals sum to a
  /// vector in their plane (no side to follow), are not sampled, and are
  /// counted here.
  bool file_normals = false;
  std::size_t unsampled_triangles = 0;
  /// Vertices whose file normal points into the closed surface its faces
  /// make (see MeshNormals::kFile); 0 when the file gives no normals, when
  /// they were not asked for (kFaces, kEstimate) or when the faces do not
  /// tell the outside (no surface is closed).
  std::size_t file_normals_inward = 0;
};

/// Sizes of an object this tool treats as plausible in metres: a longest
/// extent from 5 mm to 2 m. Outside it prepare() warns (it changes nothing).
constexpr double kPlausibleMin = 0.005;
/// Flatness ratio of the PCA classifier (ClassifierParams::flatness_ratio,
/// default 3) for a single-view cloud (planned with --viewpoint): one view
/// sees at most half of a convex object, sampled evenly in the image, so the
/// depth spread is small: a ball seen far away (orthographic, points uniform
/// over its disc) has variances r^2/4 across and r^2/18 along the view, a
/// ratio of 4.5; the sphere of host.scan seen from 8 radii measures 5.3. At 3
/// every scanned ball would be called flat (2-D) and sampled only around its
/// rim; a phone seen face-on (70 x 8 mm across its thin axis) measures 76.
constexpr double kSingleViewFlatnessRatio = 8.0;
/// Most points the up-sampler adds when PrepareOptions::capacity is 0.
constexpr std::size_t kMaxUpsampled = 2'000'000;
constexpr double kPlausibleMax = 2.0;
/// An object wider than this (1,000 km) is refused (LoadError): no units
/// mistake explains it, and its covariance or pool would overflow (a stray
/// point at 1e160 m made plan() fail with a bare 'invalid argument').
constexpr double kMaxExtent = 1e6;

/// Up-samples (meshes), gives a mesh's points normals (MeshNormals), then
/// down-samples, in place: obj.xyz, obj.normals,
/// obj.count and obj.notes change. Precondition: obj.count > 0 and
/// obj.xyz.size() == 3 * obj.count. Throws std::invalid_argument for bad options,
/// LoadError for an object wider than kMaxExtent.
PrepareReport prepare(LoadedPoints& obj, const PrepareOptions& options);

/// Voxel-grid down-sampling: the centroid (and mean normal) of the points of
/// each occupied cube of side `voxel`; returns the points kept. Cells are
/// visited in the order of their first point, so the result follows the file.
std::size_t voxel_downsample(LoadedPoints& obj, double voxel);

/// Normals of a cloud that has none, with the core's estimate_normals() on
/// `tree` (rebuilt here on obj's points; `scratch` receives the Real copy the
/// tree reads): oriented toward `viewpoint` when not null, else away from
/// the centroid. Writes obj.normals (double) and a note. Throws
/// std::runtime_error when the core fails (capacity).
void estimate_cloud_normals(LoadedPoints& obj, OctreeBase& tree, const double* viewpoint,
                            std::uint32_t k = 12);

}  // namespace hostio
}  // namespace slicegrasp
