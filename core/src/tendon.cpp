// Tendon command: see slicegrasp/tendon.hpp for the conventions.
#include "slicegrasp/tendon.hpp"

#include <cmath>

namespace slicegrasp {

Real tendon_displacement(const GripperModel& g, Real theta1, Real theta2) noexcept {
  return g.tendon.proximal_pulley_radius * (theta1 - g.finger.open_proximal) +
         g.tendon.distal_pulley_radius * (theta2 - g.finger.open_distal);
}

std::uint16_t encoder_target(Real theta, Real theta_open, std::uint16_t zero_raw) noexcept {
  constexpr Real kTwoPi = Real(6.283185307179586);
  // One turn at most (fmod is exact): lround of 1e300 rad in counts would overflow long.
  const Real turn = std::fmod(theta - theta_open, kTwoPi);
  if (!std::isfinite(turn)) return static_cast<std::uint16_t>(zero_raw % kEncoderCountsPerRev);
  const long steps = std::lround(turn * Real(kEncoderCountsPerRev) / kTwoPi);
  const long n = static_cast<long>(kEncoderCountsPerRev);
  long raw = (static_cast<long>(zero_raw) + steps) % n;
  if (raw < 0) raw += n;
  return static_cast<std::uint16_t>(raw);
}

Status tendon_command(const GripperModel& g, const Real theta[2][2],
                      const EncoderCalibration& cal, TendonCommand* out) noexcept {
  if (out == nullptr || !ok(g.validate())) return Status::kInvalidArgument;
  const FingerModel& fm = g.finger;
  const JointLimits lim[2] = {fm.proximal_limits, fm.distal_limits};
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < 2; ++j) {
      const Real t = theta[f][j];
      if (!lim[j].contains(t)) return Status::kInvalidArgument;  // NaN too
    }
  for (std::uint16_t z : cal.zero_raw)
    if (z >= kEncoderCountsPerRev) return Status::kInvalidArgument;

  const TendonModel& tm = g.tendon;
  const Real open[2] = {fm.open_proximal, fm.open_distal};
  const Real r[2] = {tm.proximal_pulley_radius, tm.distal_pulley_radius};
  const Real k[2] = {tm.proximal_stiffness, tm.distal_stiffness};
  const Real pre[2] = {tm.proximal_preload, tm.distal_preload};
  TendonCommand c;
  for (int f = 0; f < 2; ++f) {
    c.displacement_m[f] = tendon_displacement(g, theta[f][0], theta[f][1]);
    c.motor_rad[f] = c.displacement_m[f] / tm.spool_radius;
    Real hold = Real(0);
    for (int j = 0; j < 2; ++j) {
      const Real tj = (pre[j] + k[j] * (theta[f][j] - lim[j].lo)) / r[j];
      if (tj > hold) hold = tj;
      c.encoder_counts[2 * f + j] = encoder_target(theta[f][j], open[j], cal.zero_raw[2 * f + j]);
    }
    c.holding_tension_n[f] = hold;
  }
  *out = c;
  return Status::kOk;
}

}  // namespace slicegrasp
