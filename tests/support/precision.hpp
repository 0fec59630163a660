// precision.hpp — tolerances of checks written for Real = double, widened
// for a build with Real = float (SLICEGRASP_REAL_FLOAT).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "slicegrasp/types.hpp"

namespace sgtest {

/// True in a build with Real = float.
constexpr bool kRealIsFloat = sizeof(slicegrasp::Real) < sizeof(double);

/// `t_double` with Real = double, `t_float` with Real = float: for checks
/// whose float error was measured (say where) rather than derived.
inline double tol_float(double t_double, double t_float) { return kRealIsFloat ? t_float : t_double; }

/// A check's tolerance `t`, for a quantity of magnitude about `scale` (1 for
/// unit vectors, rotations, angles in rad and relative errors; metres for
/// positions). With Real = double it is `t` unchanged. With Real = float it
/// is at least 64 float roundings of `scale` (7.6e-6 * scale), since a core
/// that computes in float cannot be closer than a few of them to an answer
/// computed in double.
inline double tol(double t, double scale = 1.0) {
  constexpr double kUlps = 64.0;
  return tol_float(t, std::max(t, kUlps * static_cast<double>(std::numeric_limits<float>::epsilon()) * scale));
}

/// The tolerance `t` (rad) of a joint angle compared with a reference. With
/// Real = float it is at least 2 sqrt(float epsilon) = 6.9e-4 rad: where a
/// link only grazes the mid-plane or a point, the first-touch angle is an
/// arcsine near 1, whose error is the square root of its argument's.
inline double tol_grazing(double t) {
  return tol_float(t, std::max(t, 2.0 * std::sqrt(static_cast<double>(std::numeric_limits<float>::epsilon()))));
}

}  // namespace sgtest
