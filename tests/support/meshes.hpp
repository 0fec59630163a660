// meshes.hpp — triangle meshes with known geometry for the refinement tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "slicegrasp/refine.hpp"

namespace sgtest {

using slicegrasp::Real;
using slicegrasp::Vec3;

/// Interleaved vertices and triangle indices a TriangleMesh can view.
struct Mesh {
  std::vector<Real> xyz;
  std::vector<std::uint32_t> idx;

  std::uint32_t add(const Vec3& p) {
    xyz.push_back(p.x());
    xyz.push_back(p.y());
    xyz.push_back(p.z());
    return static_cast<std::uint32_t>(xyz.size() / 3 - 1);
  }
  void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    idx.push_back(a);
    idx.push_back(b);
    idx.push_back(c);
  }
  std::size_t vertices() const { return xyz.size() / 3; }
  slicegrasp::PointSet points() const {
    slicegrasp::PointSet p;
    p.xyz = xyz.data();
    p.count = vertices();
    return p;
  }
  slicegrasp::TriangleMesh view() const {
    slicegrasp::TriangleMesh m;
    m.vertices = points();
    m.indices = idx.data();
    m.num_triangles = idx.size() / 3;
    return m;
  }
};

/// Closed cylinder of radius r along y, |y| <= half_length, axis through c;
/// n segments around, `rings` + 1 vertex rings along y (caps are fans).
inline Mesh cylinder_y(Real r, Real half_length, const Vec3& c, int n, int rings) {
  Mesh m;
  const Real two_pi = Real(6.283185307179586);
  for (int k = 0; k <= rings; ++k) {
    const Real y = -half_length + Real(2) * half_length * Real(k) / Real(rings);
    for (int i = 0; i < n; ++i) {
      const Real a = two_pi * Real(i) / Real(n);
      m.add(c + Vec3(r * std::cos(a), y, r * std::sin(a)));
    }
  }
  const auto at = [n](int k, int i) { return static_cast<std::uint32_t>(k * n + (i % n)); };
  for (int k = 0; k < rings; ++k) {
    for (int i = 0; i < n; ++i) {
      m.tri(at(k, i), at(k, i + 1), at(k + 1, i + 1));
      m.tri(at(k, i), at(k + 1, i + 1), at(k + 1, i));
    }
  }
  const std::uint32_t c0 = m.add(c + Vec3(0, -half_length, 0));
  const std::uint32_t c1 = m.add(c + Vec3(0, half_length, 0));
  for (int i = 0; i < n; ++i) {
    m.tri(c0, at(0, i + 1), at(0, i));
    m.tri(c1, at(rings, i), at(rings, i + 1));
  }
  return m;
}

/// Axis-aligned box [lo, hi]: 8 vertices, 12 triangles.
inline Mesh box_mesh(const Vec3& lo, const Vec3& hi) {
  Mesh m;
  for (int k = 0; k < 8; ++k) {
    m.add(Vec3((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z()));
  }
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                 {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.tri(f[0], f[1], f[2]);
    m.tri(f[0], f[2], f[3]);
  }
  return m;
}

/// UV sphere of radius r at c: `stacks` latitude bands, `slices` longitudes.
inline Mesh uv_sphere(Real r, const Vec3& c, int stacks, int slices) {
  Mesh m;
  const Real pi = Real(3.141592653589793);
  const std::uint32_t top = m.add(c + Vec3(0, 0, r));
  for (int s = 1; s < stacks; ++s) {
    const Real ph = pi * Real(s) / Real(stacks);
    for (int i = 0; i < slices; ++i) {
      const Real th = Real(2) * pi * Real(i) / Real(slices);
      m.add(c + r * Vec3(std::sin(ph) * std::cos(th), std::sin(ph) * std::sin(th), std::cos(ph)));
    }
  }
  const std::uint32_t bottom = m.add(c + Vec3(0, 0, -r));
  const auto at = [slices](int s, int i) {
    return static_cast<std::uint32_t>(1 + (s - 1) * slices + (i % slices));
  };
  for (int i = 0; i < slices; ++i) m.tri(top, at(1, i), at(1, i + 1));
  for (int s = 1; s < stacks - 1; ++s) {
    for (int i = 0; i < slices; ++i) {
      m.tri(at(s, i), at(s + 1, i), at(s + 1, i + 1));
      m.tri(at(s, i), at(s + 1, i + 1), at(s, i + 1));
    }
  }
  for (int i = 0; i < slices; ++i) m.tri(bottom, at(stacks - 1, i + 1), at(stacks - 1, i));
  return m;
}

}  // namespace sgtest
