// host_tools/scan.hpp — a simulated single depth-camera view of a mesh
// (`slicegrasp scan`), so tests and users can plan on realistic partial
// clouds and compare with the plan on the full mesh.
//
// Model: a pinhole camera at `eye` looking at `target` (up vector `up`),
// `width` x `height` pixels, vertical field of view `fov_y_deg`, square pixels
// (fx = fy = (height / 2) / tan(fov_y / 2), principal point at the image
// centre). One ray per pixel centre; its nearest intersection with the
// triangles (Moller-Trumbore; every triangle is rasterised over the pixels
// of its projected bounding box into a depth buffer) is the return, so the
// object occludes itself. Range noise: the hit moves along its ray by a
// Gaussian of standard deviation `noise_m` (std::mt19937_64 seeded by `seed`:
// the same view gives the same cloud). Returns beyond `max_range_m` are
// dropped.
//
// Units: metres, object frame (the mesh's frame after its scale). Host only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace slicegrasp {
namespace hostio {

struct ScanView {
  double eye[3] = {0.4, 0.0, 0.1};  ///< camera centre, m
  double target[3] = {0, 0, 0};     ///< the optical axis passes through it, m
  double up[3] = {0, 0, 1};         ///< image "up"; not parallel to target - eye
  int width = 320, height = 240;    ///< pixels, 1..4096 each
  double fov_y_deg = 45;            ///< vertical field of view, (0, 170) degrees
  double noise_m = 0.0005;          ///< range noise sigma, m, >= 0
  double max_range_m = 10;          ///< > 0
  std::uint64_t seed = 1;
};

struct ScanResult {
  std::vector<double> xyz;           ///< 3 per return, metres, object frame
  std::vector<std::size_t> pixels;   ///< per return, its pixel (row * width + column), increasing
  std::size_t width = 0, height = 0; ///< the image, pixels
  std::size_t rays() const { return width * height; }  ///< one per pixel
  /// Returns on the image's outermost rows and columns (mesh_io.hpp's
  /// on_image_border()): an object with any may extend beyond the view.
  std::size_t border_returns() const;
};

/// Scans `triangles` (9 coordinates per triangle, as LoadedPoints::triangles).
/// Throws std::invalid_argument for a view outside the ranges above.
ScanResult simulate_scan(const std::vector<double>& triangles, const ScanView& view);

/// Writes the scan as an organized binary PCD, as a depth camera's driver
/// does (FIELDS x y z, float; WIDTH x HEIGHT the image, pixels in row order,
/// NaN where a ray saw nothing), with VIEWPOINT at `eye`, replacing `path`
/// only once the whole file is written (io/output_file.hpp). The loader drops
/// the NaN pixels and keeps the image's size and the returns on its border
/// (LoadedPoints::image_border_points). Throws std::runtime_error when it
/// cannot be written.
void write_pcd(const std::string& path, const ScanResult& scan, const double eye[3]);

}  // namespace hostio
}  // namespace slicegrasp
