// slicegrasp/types.hpp — the vocabulary every other core header speaks.
//
// Why it exists: one place for the scalar type, the fixed-size Eigen types, the
// error enum and the two non-owning views (Span, PointSet) so the core can read
// caller-owned memory and write into caller-provided buffers without ever
// allocating.
//
// Units: all lengths in metres, all angles in radians, unless a name says
// otherwise (`_deg`, `_mm`).
// Frames: "object frame" is the frame the caller's points are expressed in.
//
// No heap, no exceptions, no RTTI. Safe to include from firmware.
#pragma once

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products of the public Vec3
#include <Eigen/LU>        // determinants of the public Mat3

namespace slicegrasp {

/// Scalar used throughout the core. `double` by default; define
/// SLICEGRASP_REAL_FLOAT=1 for single-precision FPUs (Cortex-M4F).
#if defined(SLICEGRASP_REAL_FLOAT) && SLICEGRASP_REAL_FLOAT
using Real = float;
#else
using Real = double;
#endif

using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;

/// Error values of every core function. Negative values are errors; `kOk` is 0.
/// Values are stable (they appear in logs and over CAN later): never renumber.
enum class Status : std::int8_t {
  kOk = 0,
  kCapacityExceeded = -1,  ///< a compile-time capacity or a caller buffer is too small
  kEmptyInput = -2,        ///< no points (or fewer than an operation needs)
  kInvalidArgument = -3,   ///< a parameter is out of its documented range / not finite
  kDegenerate = -4,        ///< input geometry admits no answer (e.g. zero-extent cloud)
  kNotFound = -5,          ///< a search finished without a result (e.g. no contact)
};

/// Stable, human-readable name of a status ("ok", "capacity exceeded", ...).
const char* to_string(Status s) noexcept;

/// True for kOk.
constexpr bool ok(Status s) noexcept { return s == Status::kOk; }

/// True when `v` is finite and not zero, so it has a direction (a surface
/// normal, an axis). Tests the largest component, so no norm can overflow.
inline bool has_direction(const Vec3& v) noexcept {
  return v.allFinite() && v.cwiseAbs().maxCoeff() > Real(0);
}

/// `v` as a unit vector, scaled by its largest component before it is
/// normalized, so no norm overflows or underflows (1e300 or 1e-300 entries).
/// Precondition: has_direction(v).
inline Vec3 unit_direction(const Vec3& v) noexcept {
  return (v / v.cwiseAbs().maxCoeff()).normalized();
}

/// True when `R` is a proper rotation to within rounding: every entry of
/// R^T R - I at most 1e-4 in magnitude, det(R) > 0, all entries finite. A pose
/// (gripper frame to object frame) must hold one; a scaled, singular or
/// mirrored R would give contacts computed in a distorted frame.
inline bool is_rotation(const Mat3& R) noexcept {
  return R.allFinite() && (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= Real(1e-4) &&
         R.determinant() > Real(0);
}

/// A non-owning view of `size` contiguous T (C++17 has no std::span).
/// Precondition: `data` points at `size` valid objects, or size == 0.
template <typename T>
struct Span {
  T* data = nullptr;
  std::size_t size = 0;

  constexpr Span() noexcept = default;
  constexpr Span(T* d, std::size_t n) noexcept : data(d), size(n) {}
  template <std::size_t N>
  constexpr Span(T (&a)[N]) noexcept : data(a), size(N) {}  // NOLINT: implicit by design

  constexpr T& operator[](std::size_t i) const noexcept { return data[i]; }
  constexpr T* begin() const noexcept { return data; }
  constexpr T* end() const noexcept { return data + size; }
  constexpr bool empty() const noexcept { return size == 0; }
};

/// A read-only view over caller-owned point positions (and optional normals).
///
/// Layout: `xyz` holds `count` points, point i at xyz[i*stride + 0..2] (metres,
/// object frame). `normals`, when not null, has the same layout and holds
/// outward unit normals. The core never copies these arrays; they must outlive
/// every structure (octree, planner) built on them.
struct PointSet {
  const Real* xyz = nullptr;
  const Real* normals = nullptr;
  std::size_t count = 0;
  std::size_t stride = 3;  ///< in Reals, >= 3

  /// Position of point i. Precondition: i < count.
  Eigen::Map<const Vec3> point(std::size_t i) const noexcept {
    return Eigen::Map<const Vec3>(xyz + i * stride);
  }
  /// Normal of point i. Precondition: has_normals() and i < count.
  Eigen::Map<const Vec3> normal(std::size_t i) const noexcept {
    return Eigen::Map<const Vec3>(normals + i * stride);
  }
  bool has_normals() const noexcept { return normals != nullptr; }
  /// kOk when the view is usable: non-null xyz when count > 0, stride >= 3.
  Status validate() const noexcept;
};

/// Axis-aligned box in the object frame, metres. Empty when any lo > hi.
/// Like Eigen's types it is uninitialised by default (so arrays of octree nodes
/// cost nothing to construct); set lo and hi before use.
struct Aabb {
  Vec3 lo;
  Vec3 hi;

  bool empty() const noexcept { return (lo.array() > hi.array()).any(); }
  bool contains(const Vec3& p) const noexcept {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  bool intersects(const Aabb& o) const noexcept {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
};

/// A plane slab {p : |n.p - offset| <= half_thickness}; n unit length.
struct Slab {
  Vec3 normal = Vec3::UnitZ();
  Real offset = Real(0);          ///< metres, signed distance of the mid-plane
  Real half_thickness = Real(0);  ///< metres, >= 0

  bool contains(const Vec3& p) const noexcept {
    const Real d = normal.dot(p) - offset;
    return d <= half_thickness && -d <= half_thickness;
  }
};

}  // namespace slicegrasp
