// shapes.hpp — seeded point generators with known geometry for the tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "slicegrasp/types.hpp"

namespace sgtest {

using slicegrasp::Real;
using slicegrasp::Vec3;
constexpr Real kPi = Real(3.14159265358979323846);

/// Interleaved xyz (and optionally normals) that a PointSet can view.
struct Cloud {
  std::vector<Real> xyz;
  std::vector<Real> nrm;
  std::size_t size() const { return xyz.size() / 3; }
  void add(const Vec3& p) { xyz.insert(xyz.end(), {p.x(), p.y(), p.z()}); }
  void add(const Vec3& p, const Vec3& n) {
    add(p);
    nrm.insert(nrm.end(), {n.x(), n.y(), n.z()});
  }
  Vec3 point(std::size_t i) const { return Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); }
  slicegrasp::PointSet view(bool with_normals = false) const {
    slicegrasp::PointSet ps;
    ps.xyz = xyz.data();
    ps.normals = (with_normals && !nrm.empty()) ? nrm.data() : nullptr;
    ps.count = size();
    return ps;
  }
  void transform(const slicegrasp::Mat3& R, const Vec3& t) {
    for (std::size_t i = 0; i < size(); ++i) {
      const Vec3 p = R * point(i) + t;
      for (int k = 0; k < 3; ++k) xyz[3 * i + static_cast<std::size_t>(k)] = p(k);
      if (!nrm.empty()) {
        const Vec3 n = R * Vec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
        for (int k = 0; k < 3; ++k) nrm[3 * i + static_cast<std::size_t>(k)] = n(k);
      }
    }
  }
};

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  Real uniform(Real lo, Real hi) {
    return lo + (hi - lo) * static_cast<Real>(gen() >> 11) * Real(1.0 / 9007199254740992.0);
  }
  /// A point uniform in the box [lo, hi], drawn z, then y, then x. Writing
  /// Vec3(uniform(), uniform(), uniform()) leaves the order of the draws to the
  /// compiler: GCC takes them right to left on x86-64 but not on aarch64, so one
  /// seed gave each platform other clouds. z first keeps x86-64's clouds.
  Vec3 in_box(const Vec3& lo, const Vec3& hi) {
    const Real z = uniform(lo.z(), hi.z());
    const Real y = uniform(lo.y(), hi.y());
    const Real x = uniform(lo.x(), hi.x());
    return Vec3(x, y, z);
  }
  Vec3 unit() {
    const Real z = uniform(-1, 1), a = uniform(0, 2 * kPi), r = std::sqrt(std::max(Real(0), 1 - z * z));
    return Vec3(r * std::cos(a), r * std::sin(a), z);
  }
};

/// n points uniformly on a sphere (Fibonacci lattice: deterministic, even).
inline Cloud fibonacci_sphere(std::size_t n, Real radius, const Vec3& c = Vec3::Zero()) {
  Cloud cl;
  const Real golden = kPi * (3 - std::sqrt(Real(5)));
  for (std::size_t i = 0; i < n; ++i) {
    const Real z = 1 - (2 * static_cast<Real>(i) + 1) / static_cast<Real>(n);
    const Real r = std::sqrt(std::max(Real(0), 1 - z * z));
    const Real a = golden * static_cast<Real>(i);
    const Vec3 u(r * std::cos(a), r * std::sin(a), z);
    cl.add(c + radius * u, u);
  }
  return cl;
}

/// Random points on the surface of a closed cylinder along `axis` (unit), caps included.
inline Cloud cylinder_surface(Rng& rng, std::size_t n, Real radius, Real length,
                              const Vec3& axis = Vec3::UnitZ()) {
  Vec3 u = axis.unitOrthogonal(), v = axis.cross(u);
  Cloud cl;
  const Real side = 2 * kPi * radius * length, cap = kPi * radius * radius;
  for (std::size_t i = 0; i < n; ++i) {
    const Real pick = rng.uniform(0, side + 2 * cap);
    if (pick < side) {
      const Real a = rng.uniform(0, 2 * kPi), h = rng.uniform(-length / 2, length / 2);
      const Vec3 radial = std::cos(a) * u + std::sin(a) * v;
      cl.add(h * axis + radius * radial, radial);
    } else {
      const Real a = rng.uniform(0, 2 * kPi), r = radius * std::sqrt(rng.uniform(0, 1));
      const Real s = pick < side + cap ? Real(1) : Real(-1);
      cl.add(s * length / 2 * axis + r * (std::cos(a) * u + std::sin(a) * v), s * axis);
    }
  }
  return cl;
}

/// Random points on the surface of an axis-aligned box of half-extents h.
inline Cloud box_surface(Rng& rng, std::size_t n, const Vec3& h, const Vec3& c = Vec3::Zero()) {
  const Real ax = h.y() * h.z(), ay = h.x() * h.z(), az = h.x() * h.y();
  Cloud cl;
  for (std::size_t i = 0; i < n; ++i) {
    const Real pick = rng.uniform(0, ax + ay + az);
    const int face = pick < ax ? 0 : (pick < ax + ay ? 1 : 2);
    const Real s = rng.uniform(0, 1) < Real(0.5) ? Real(-1) : Real(1);
    Vec3 p = rng.in_box(-h, h);
    p(face) = s * h(face);
    Vec3 nn = Vec3::Zero();
    nn(face) = static_cast<Real>(s);
    cl.add(c + p, nn);
  }
  return cl;
}

/// A regular grid on the faces of a box (exact, no randomness), spacing ~`step`.
inline Cloud box_grid(const Vec3& h, Real step, const Vec3& c = Vec3::Zero()) {
  Cloud cl;
  for (int face = 0; face < 3; ++face) {
    const int a = (face + 1) % 3, b = (face + 2) % 3;
    const int na = static_cast<int>(std::ceil(2 * h(a) / step)), nb = static_cast<int>(std::ceil(2 * h(b) / step));
    for (int s = -1; s <= 1; s += 2) {
      for (int i = 0; i <= na; ++i) {
        for (int j = 0; j <= nb; ++j) {
          Vec3 p;
          p(face) = static_cast<Real>(s) * h(face);
          p(a) = -h(a) + 2 * h(a) * static_cast<Real>(i) / static_cast<Real>(na);
          p(b) = -h(b) + 2 * h(b) * static_cast<Real>(j) / static_cast<Real>(nb);
          Vec3 nn = Vec3::Zero();
          nn(face) = static_cast<Real>(s);
          cl.add(c + p, nn);
        }
      }
    }
  }
  return cl;
}

inline Cloud uniform_cube(Rng& rng, std::size_t n, Real half) {
  Cloud cl;
  for (std::size_t i = 0; i < n; ++i) cl.add(rng.in_box(Vec3::Constant(-half), Vec3::Constant(half)));
  return cl;
}

inline slicegrasp::Mat3 random_rotation(Rng& rng) {
  const Vec3 a = rng.unit();
  Vec3 b = rng.unit();
  b = (b - b.dot(a) * a).normalized();
  slicegrasp::Mat3 R;
  R.col(0) = a;
  R.col(1) = b;
  R.col(2) = a.cross(b);
  return R;
}

}  // namespace sgtest
