// gripper.cpp — the default gripper, its validation and planar kinematics.
#include "slicegrasp/gripper.hpp"

#include <algorithm>
#include <cmath>

namespace slicegrasp {
namespace {

constexpr Real kPi = Real(3.14159265358979323846);
constexpr Real deg(Real d) { return d * kPi / Real(180); }

bool pos(Real v) { return std::isfinite(v) && v > Real(0); }
bool nonneg(Real v) { return std::isfinite(v) && v >= Real(0); }
bool limits_ok(const JointLimits& l) {
  return std::isfinite(l.lo) && std::isfinite(l.hi) && l.lo <= l.hi && l.hi - l.lo <= kPi;
}

// The largest tendon command an angle inside the limits can give (tendon.hpp's
// formulas with |theta - open| and theta - lo at their bound hi - lo), finite.
// Rounding is monotonic, so every command is then finite too (a stiffness of
// 1e308 or a spool radius of 1e-320 gave an infinite holding tension or motor
// angle from a gripper that validated).
bool tendon_bounded(const FingerModel& f, const TendonModel& t) {
  const Real s1 = f.proximal_limits.hi - f.proximal_limits.lo;
  const Real s2 = f.distal_limits.hi - f.distal_limits.lo;
  const Real x = t.proximal_pulley_radius * s1 + t.distal_pulley_radius * s2;
  const Real hold1 = (t.proximal_preload + t.proximal_stiffness * s1) / t.proximal_pulley_radius;
  const Real hold2 = (t.distal_preload + t.distal_stiffness * s2) / t.distal_pulley_radius;
  return std::isfinite(x / t.spool_radius) && std::isfinite(hold1) && std::isfinite(hold2);
}

}  // namespace

GripperModel default_gripper() noexcept {
  GripperModel g;
  g.palm_width = Real(0.100);
  g.palm_depth = Real(0.024);
  g.palm_thickness = Real(0.030);
  g.finger_spacing = Real(0.070);
  FingerModel& f = g.finger;
  f.knuckle_height = Real(0.020);
  f.knuckle_width = Real(0.016);
  f.proximal_length = Real(0.050);
  f.distal_length = Real(0.040);
  f.link_width = Real(0.020);
  f.proximal_thickness = Real(0.012);
  f.distal_thickness = Real(0.010);
  f.proximal_limits = JointLimits{deg(-20), deg(90)};
  f.distal_limits = JointLimits{deg(0), deg(100)};
  f.open_proximal = deg(-20);
  f.open_distal = deg(0);
  TendonModel& t = g.tendon;
  t.proximal_pulley_radius = Real(0.008);
  t.distal_pulley_radius = Real(0.005);
  t.proximal_stiffness = Real(0.02);
  t.distal_stiffness = Real(0.05);
  t.proximal_preload = Real(0.005);
  t.distal_preload = Real(0.010);
  t.spool_radius = Real(0.006);
  return g;
}

Real palm_grasp_min_width(const GripperModel& g) noexcept {
  const Real a = g.finger_spacing * Real(0.5), h = g.finger.knuckle_height;
  const Real reach = g.finger_reach();
  const Real meet = a < reach ? std::asin(a / reach) : Real(1.5707963267948966);
  // above -85 degrees, where 1 + sin stays well away from 0
  const Real th = std::max(Real(-1.4835298641951802), std::min(meet, g.finger.proximal_limits.hi));
  return Real(2) * (a * std::cos(th) + h * std::sin(th)) / (Real(1) + std::sin(th));
}

Real pinch_standoff(const GripperModel& g, Real half_width) noexcept {
  const FingerModel& f = g.finger;
  const Real r = half_width > Real(0) ? half_width : Real(0);
  const Real a = g.finger_spacing * Real(0.5), h = f.knuckle_height;
  const Real reach = g.finger_reach();
  const Real t = std::min(reach, std::max(reach - r, f.proximal_length + Real(0.5) * f.distal_length));
  const Real rt = std::sqrt(t * t + r * r);
  if (!(a < rt)) return h + f.proximal_length;
  Real th = std::asin(a / rt) - std::atan2(r, t);
  th = std::max(f.open_proximal, std::min(th, f.proximal_limits.hi));
  return h + t * std::cos(th) - r * std::sin(th);
}

Status GripperModel::validate(const char** why) const noexcept {
  const char* bad = nullptr;
  const FingerModel& f = finger;
  const TendonModel& t = tendon;
  if (!pos(palm_width)) bad = "palm_width must be > 0";
  else if (!pos(palm_depth)) bad = "palm_depth must be > 0";
  else if (!nonneg(palm_thickness)) bad = "palm_thickness must be >= 0";
  else if (!pos(finger_spacing)) bad = "finger_spacing must be > 0";
  else if (!nonneg(f.knuckle_height)) bad = "finger.knuckle_height must be >= 0";
  else if (!pos(f.knuckle_width)) bad = "finger.knuckle_width must be > 0";
  else if (!pos(f.proximal_length)) bad = "finger.proximal_length must be > 0";
  else if (!pos(f.distal_length)) bad = "finger.distal_length must be > 0";
  else if (!pos(f.link_width)) bad = "finger.link_width must be > 0";
  else if (!nonneg(f.proximal_thickness)) bad = "finger.proximal_thickness must be >= 0";
  else if (!nonneg(f.distal_thickness)) bad = "finger.distal_thickness must be >= 0";
  else if (!limits_ok(f.proximal_limits)) bad = "finger.proximal_limits: need lo <= hi, hi - lo <= pi";
  else if (!limits_ok(f.distal_limits)) bad = "finger.distal_limits: need lo <= hi, hi - lo <= pi";
  else if (!f.proximal_limits.contains(f.open_proximal))
    bad = "finger.open_proximal must lie inside proximal_limits";
  else if (!f.distal_limits.contains(f.open_distal))
    bad = "finger.open_distal must lie inside distal_limits";
  else if (palm_width < finger_spacing + f.knuckle_width)
    bad = "palm_width must be >= finger_spacing + knuckle_width";
  else if (!pos(t.distal_pulley_radius)) bad = "tendon.distal_pulley_radius must be > 0";
  else if (!(pos(t.proximal_pulley_radius) && t.proximal_pulley_radius > t.distal_pulley_radius))
    bad = "tendon: need proximal_pulley_radius > distal_pulley_radius (tau1 > tau2)";
  else if (!pos(t.proximal_stiffness)) bad = "tendon.proximal_stiffness must be > 0";
  else if (!(pos(t.distal_stiffness) && t.distal_stiffness > t.proximal_stiffness))
    bad = "tendon: need distal_stiffness > proximal_stiffness (k2/k1 > 1)";
  else if (!nonneg(t.proximal_preload) || !nonneg(t.distal_preload))
    bad = "tendon preloads must be >= 0";
  else if (!pos(t.spool_radius)) bad = "tendon.spool_radius must be > 0";
  else if (!tendon_bounded(f, t))
    bad = "tendon: the command at the joint limits overflows (a stiffness or preload too large, or a radius "
          "too small)";
  if (why != nullptr) *why = bad;
  return bad == nullptr ? Status::kOk : Status::kInvalidArgument;
}

FingerPoints finger_points(const GripperModel& g, int f, Real theta1, Real theta2) noexcept {
  const Real sg = f == 0 ? Real(1) : Real(-1);
  const FingerModel& fm = g.finger;
  FingerPoints p;
  p.proximal_joint = Vec2(-sg * g.finger_spacing * Real(0.5), fm.knuckle_height);
  p.distal_joint = p.proximal_joint +
                   fm.proximal_length * Vec2(sg * std::sin(theta1), std::cos(theta1));
  p.tip = p.distal_joint +
          fm.distal_length * Vec2(sg * std::sin(theta1 + theta2), std::cos(theta1 + theta2));
  return p;
}

}  // namespace slicegrasp
