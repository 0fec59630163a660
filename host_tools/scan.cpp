// host_tools/scan.cpp — see scan.hpp.
#include "scan.hpp"

#include "io/output_file.hpp"
#include "mesh_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

namespace slicegrasp {
namespace hostio {
namespace {

struct V {
  double x, y, z;
};
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V operator*(V a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V cross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V unit(V a) {
  const double l = std::sqrt(dot(a, a));
  return a * (1.0 / l);
}

// Ray o + t d against triangle (a, b, c): t > 0 of the hit, or +inf.
double intersect(V o, V d, V a, V b, V c) {
  const V e1 = b - a, e2 = c - a, p = cross(d, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-18) return HUGE_VAL;
  const double inv = 1.0 / det;
  const V s = o - a;
  const double u = dot(s, p) * inv;
  if (u < 0 || u > 1) return HUGE_VAL;
  const V q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < 0 || u + v > 1) return HUGE_VAL;
  const double t = dot(e2, q) * inv;
  return t > 1e-9 ? t : HUGE_VAL;
}

}  // namespace

ScanResult simulate_scan(const std::vector<double>& tri, const ScanView& v) {
  if (v.width < 1 || v.width > 4096 || v.height < 1 || v.height > 4096) {
    throw std::invalid_argument("scan: resolution must be 1..4096 pixels each way");
  }
  if (!(v.fov_y_deg > 0 && v.fov_y_deg < 170)) throw std::invalid_argument("scan: field of view must be in (0, 170) degrees");
  if (!(v.noise_m >= 0) || !std::isfinite(v.noise_m)) throw std::invalid_argument("scan: noise must be >= 0 m");
  if (!(v.max_range_m > 0)) throw std::invalid_argument("scan: max range must be > 0 m");
  const V eye{v.eye[0], v.eye[1], v.eye[2]}, target{v.target[0], v.target[1], v.target[2]};
  const V up0{v.up[0], v.up[1], v.up[2]};
  const V fwd0 = target - eye;
  if (!(dot(fwd0, fwd0) > 1e-18)) throw std::invalid_argument("scan: the eye is at the target");
  const V fwd = unit(fwd0);
  const V right0 = cross(fwd, up0);
  if (!(dot(right0, right0) > 1e-12)) throw std::invalid_argument("scan: the up vector is parallel to the view direction");
  const V right = unit(right0), down = cross(fwd, right);  // image x right, y down
  const double f = (v.height / 2.0) / std::tan(v.fov_y_deg * 3.14159265358979323846 / 360.0);
  const double cx = v.width / 2.0, cy = v.height / 2.0;
  const std::size_t W = static_cast<std::size_t>(v.width), H = static_cast<std::size_t>(v.height);
  std::vector<double> depth(W * H, HUGE_VAL);  // ray parameter t (|d| = 1: range)
  const auto ray = [&](std::size_t px, std::size_t py) {
    return unit(fwd * f + right * (static_cast<double>(px) + 0.5 - cx) + down * (static_cast<double>(py) + 0.5 - cy));
  };
  for (std::size_t k = 0; k + 8 < tri.size(); k += 9) {
    const V a{tri[k], tri[k + 1], tri[k + 2]}, b{tri[k + 3], tri[k + 4], tri[k + 5]}, c{tri[k + 6], tri[k + 7], tri[k + 8]};
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    bool behind = false;
    for (const V* p : {&a, &b, &c}) {
      const V r = *p - eye;
      const double z = dot(r, fwd);
      if (!(z > 1e-9)) {
        behind = true;
        break;
      }
      const double u = cx + f * dot(r, right) / z, w = cy + f * dot(r, down) / z;
      lo[0] = std::min(lo[0], u);
      hi[0] = std::max(hi[0], u);
      lo[1] = std::min(lo[1], w);
      hi[1] = std::max(hi[1], w);
    }
    if (behind) continue;  // objects are in front of the camera; a triangle across it is skipped
    const double x0 = std::max(0.0, std::floor(lo[0] - 0.5)), x1 = std::min(static_cast<double>(W) - 1, std::ceil(hi[0]));
    const double y0 = std::max(0.0, std::floor(lo[1] - 0.5)), y1 = std::min(static_cast<double>(H) - 1, std::ceil(hi[1]));
    if (x0 > x1 || y0 > y1) continue;
    for (auto py = static_cast<std::size_t>(y0); py <= static_cast<std::size_t>(y1); ++py) {
      for (auto px = static_cast<std::size_t>(x0); px <= static_cast<std::size_t>(x1); ++px) {
        const double t = intersect(eye, ray(px, py), a, b, c);
        double& d = depth[py * W + px];
        if (t < d) d = t;
      }
    }
  }
  ScanResult out;
  out.width = W;
  out.height = H;
  std::mt19937_64 rng(v.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t py = 0; py < H; ++py) {
    for (std::size_t px = 0; px < W; ++px) {
      double t = depth[py * W + px];
      if (!(t <= v.max_range_m)) continue;
      if (v.noise_m > 0) t += v.noise_m * noise(rng);
      const V p = eye + ray(px, py) * t;
      out.xyz.insert(out.xyz.end(), {p.x, p.y, p.z});
      out.pixels.push_back(py * W + px);
    }
  }
  return out;
}

std::size_t ScanResult::border_returns() const {
  std::size_t n = 0;
  for (const std::size_t p : pixels) n += on_image_border(p, width, height) ? 1u : 0u;
  return n;
}

void write_pcd(const std::string& path, const ScanResult& scan, const double eye[3]) {
  if (scan.pixels.size() * 3 != scan.xyz.size()) {
    throw std::invalid_argument("scan: the result's pixels do not match its returns");
  }
  OutputFile out;
  out.open(path, "scan");
  std::ostream& f = out.stream();
  f << "# .PCD v0.7 - Point Cloud Data file format (slicegrasp scan, organized)\nVERSION 0.7\nFIELDS x y z\n"
       "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
    << scan.width << "\nHEIGHT " << scan.height << "\nVIEWPOINT " << eye[0] << " " << eye[1] << " " << eye[2]
    << " 1 0 0 0\nPOINTS " << scan.rays() << "\nDATA binary\n";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t next = 0;  // the next return, in pixel order
  for (std::size_t pixel = 0; pixel < scan.rays(); ++pixel) {
    float v[3] = {nan, nan, nan};
    if (next < scan.pixels.size() && scan.pixels[next] == pixel) {
      for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(scan.xyz[3 * next + static_cast<std::size_t>(k)]);
      ++next;
    }
    f.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  if (next != scan.pixels.size()) throw std::invalid_argument("scan: the result's pixels are not in increasing order");
  out.commit();
}

}  // namespace hostio
}  // namespace slicegrasp
