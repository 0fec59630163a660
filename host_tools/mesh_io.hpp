// host_tools/mesh_io.hpp — loading objects from mesh and point-cloud files.
//
// Why it exists: the planner reads a PointSet (caller-owned xyz in metres);
// real objects come as OBJ, STL, PLY or OFF files. This host-only library
// (slicegrasp_hostio) turns such a file into one flat array of points, with
// assimp, so the command line and the tests share one loader.
//
// What a load does:
//  * reads the file with assimp (aiProcess_JoinIdenticalVertices); any format
//    assimp knows is accepted, OBJ / STL / PLY / OFF are the tested ones;
//  * collects the vertices of every mesh of the scene, each transformed by the
//    accumulated transforms of the nodes that reference it (a mesh referenced
//    by no node is taken untransformed, once);
//  * point clouds (meshes of points only, e.g. a PLY or OBJ with vertices and
//    no faces) load like meshes: their vertices are the points; an ASCII OFF
//    with no faces, which assimp refuses, is read by a small reader here;
//  * before assimp runs, the element counts an OFF or PLY header declares must
//    fit in the file's size (assimp reserves memory for them first: a corrupt
//    count would cost tens of GB before it fails), and an ASCII OFF or PLY
//    must hold at least as many numbers as they need (assimp fills the
//    vertices of a truncated file with zeros);
//  * every vertex is checked for a non-finite coordinate before
//    aiProcess_JoinIdenticalVertices runs (that step would merge a NaN
//    vertex into a finite one);
//  * multiplies every coordinate by `scale` (file units to metres);
//  * removes exactly-equal points (after the transform and the scale; -0 and
//    +0 are equal), keeping the first occurrence, so the order follows the file.
//
// Precision: assimp (as Debian builds it) stores coordinates as float, so
// points are exact to about 7 significant digits (0.1 um at 1 m) — far below
// the planner's 0.5 mm contact tolerance.
//
// Heap and exceptions are used here (host edge); the core is never called.
// Every failure throws LoadError, whose what() is "FILE: problem".
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace slicegrasp {
namespace hostio {

/// Any failure of load_points(): missing or unreadable file, assimp's own
/// error, no vertices, a non-finite coordinate, more points than max_points.
class LoadError : public std::runtime_error {
 public:
  LoadError(const std::string& path, const std::string& problem)
      : std::runtime_error(path + ": " + problem), path_(path), problem_(problem) {}
  const std::string& path() const noexcept { return path_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

struct LoadOptions {
  /// File units to metres: 1 for m, 0.001 for mm. Positive and finite, else
  /// std::invalid_argument.
  double scale = 1.0;
  /// Largest number of (distinct) points accepted; 0 = no limit. The error
  /// names this limit and `capacity_name`.
  std::size_t max_points = 0;
  /// How the limit is named in the error (e.g. "kMaxPoints").
  std::string capacity_name = "max_points";
  /// Also collect the faces as triangles (LoadedPoints::triangles): polygons
  /// are split into fans, points and lines are left out.
  bool triangles = false;
};

struct LoadedPoints {
  std::string path;
  std::string format;            ///< importer name, e.g. "Wavefront Object Importer"
  std::vector<double> xyz;       ///< 3 * count coordinates, metres
  std::size_t count = 0;         ///< distinct points
  std::size_t raw_vertices = 0;  ///< vertices read over all meshes (and node instances)
  std::size_t meshes = 0;        ///< meshes in the scene
  std::size_t faces = 0;         ///< faces over all meshes (points of a cloud count as faces
                                 ///< when assimp stores them so)
  bool point_cloud = false;      ///< no mesh has a face of 3 or more vertices
  /// With LoadOptions::triangles: 9 coordinates per triangle (three corners,
  /// metres, after the node transforms and the scale, in the file's winding).
  std::vector<double> triangles;
  /// Outward unit normals, 3 * count, when the file gives them (a cloud's PLY
  /// nx ny nz, PCD normal_x..z, XYZ columns 4-6; a mesh's OBJ vn, PLY nx ny nz
  /// or glTF NORMAL, for every vertex, turned by the node transforms: see
  /// load_points()) or the preparation step computed them; empty otherwise
  /// (the core then estimates a normal at each contact).
  std::vector<double> normals;
  /// What was repaired or changed on the way (dropped invalid points,
  /// down-sampling, up-sampling, unit warnings), one sentence each.
  std::vector<std::string> notes;
  /// Distinct points as loaded, before prepare() (prepare.hpp) changed them;
  /// 0 = not prepared (then it is `count`).
  std::size_t loaded = 0;
  /// An organized cloud (a PCD of WIDTH > 1 and HEIGHT > 1, pixels in row
  /// order; NaN where the sensor saw nothing): its image size in pixels, and
  /// the finite returns on the image's outermost rows and columns
  /// (on_image_border()), counted as read (before merging equal points or
  /// down-sampling). An object with returns there may extend beyond the
  /// view, so the box completion leaves it as seen. All 0 for an unorganized
  /// cloud or a mesh.
  std::size_t image_width = 0, image_height = 0;
  std::size_t image_border_points = 0;
};

/// Whether pixel `index` (row-major: row index / width, column index % width)
/// of a width x height image lies on its first or last row or column.
/// Precondition: index < width * height.
inline bool on_image_border(std::size_t index, std::size_t width, std::size_t height) {
  const std::size_t row = index / width, col = index % width;
  return row == 0 || row + 1 == height || col == 0 || col + 1 == width;
}

/// One file the mesh importer opened: `file` as assimp named it, while
/// loading `model` (the model itself, or a file it refers to such as an OBJ's
/// mtllib or a glTF's buffers).
struct ImporterOpen {
  std::string model;
  std::string file;
};

/// The record of `path` when it names a file the mesh importer opened in this
/// process (the same device and inode, as same_file() compares; the model
/// that opened it first), whether the model then loaded or not; null for any
/// other file, one that does not exist, or one that is not regular. The
/// point-cloud readers read only the file they are given and are not
/// recorded. Commands check their outputs with it before they replace them:
/// no output may replace a file a model reads. One stat and a map lookup.
/// Not thread-safe (the command line loads one file at a time).
const ImporterOpen* importer_opened(const std::string& path);

/// Keeps the first of every set of exactly-equal points (-0 == +0), in file
/// order; `normals` (3 per point, or null / empty) follows the points. The
/// kept point has the first one's normal, or with `mean_normals` (unit
/// normals: a mesh's vertices at one position, such as a flat-shaded cube's
/// corner) the normalised mean of the set's, the first one's where they
/// cancel. Precondition: every coordinate finite (the loaders refuse others
/// first). Returns the number of points kept; xyz (and normals) are resized to it.
std::size_t deduplicate(std::vector<double>& xyz, std::vector<double>* normals = nullptr,
                        bool mean_normals = false);

/// Throws LoadError unless `path` is an existing, readable, non-empty regular
/// file whose header (OFF, PLY) declares no more elements than its size holds.
/// `kind` names what the file should be in the message for a directory.
void check_readable(const std::string& path, const char* kind = "mesh file");

/// Scale of a unit name: "m" 1, "cm" 0.01, "mm" 0.001 (also "metre(s)",
/// "meter(s)"). Throws std::invalid_argument for any other name.
double unit_scale(const std::string& unit);

/// Loads `path`. Throws LoadError (see above) or std::invalid_argument (bad options).
LoadedPoints load_points(const std::string& path, const LoadOptions& options = {});

}  // namespace hostio
}  // namespace slicegrasp
