// plant.cpp — the simulated tendon gripper (see plant.hpp).
#include "slicegrasp/mock/plant.hpp"

#include <algorithm>
#include <cmath>

#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace mock {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kLsb = 2 * kPi / SGP_ENCODER_COUNTS;
constexpr double kSweepStep = 1e-3;
constexpr double kSlackRamp = 1e-4;  // m of tendon over which the spring preload builds up
}  // namespace

const char* to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::kLimit: return "limit";
    case StopReason::kContact: return "contact";
    case StopReason::kMidPlane: return "mid-plane";
  }
  return "?";
}

GripperPlant::GripperPlant(const GripperModel& g, const PlantConfig& c) noexcept
    : g_(g), cfg_(c), rng_(c.seed * 0x9E3779B97F4A7C15ull + 1) {
  for (int f = 0; f < 2; ++f) {
    theta_[f][0] = static_cast<double>(g.finger.open_proximal);
    theta_[f][1] = static_cast<double>(g.finger.open_distal);
  }
  compute_stops();
}

bool GripperPlant::set_object(const double* xyz, std::size_t count, const Pose& pose) {
  slab_count_ = 0;
  slab_x_.clear();
  slab_z_.clear();
  if (xyz == nullptr || count == 0) {
    compute_stops();
    return false;
  }
  const double half = 0.5 * static_cast<double>(std::max(g_.palm_depth, g_.finger.link_width));
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3 p(static_cast<Real>(xyz[3 * i]), static_cast<Real>(xyz[3 * i + 1]),
                 static_cast<Real>(xyz[3 * i + 2]));
    const Vec3 q = pose.to_gripper(p);
    if (std::abs(static_cast<double>(q.y())) > half) continue;
    slab_x_.push_back(static_cast<double>(q.x()));
    slab_z_.push_back(static_cast<double>(q.z()));
    ++slab_count_;
  }
  compute_stops();
  return true;
}

// Does moving `joint` of `finger` from angle a to angle b (the other joint at
// `other`) sweep a link across an object point, or a link end across x = 0?
bool GripperPlant::crosses(int finger, int joint, double a, double b, double other) const noexcept {
  const double t1a = joint == 0 ? a : other, t1b = joint == 0 ? b : other;
  const double t2a = joint == 0 ? other : a, t2b = joint == 0 ? other : b;
  const FingerPoints pa = finger_points(g_, finger, static_cast<Real>(t1a), static_cast<Real>(t2a));
  const FingerPoints pb = finger_points(g_, finger, static_cast<Real>(t1b), static_cast<Real>(t2b));
  const double side = finger == 0 ? 1.0 : -1.0;  // finger 0 closes toward +x
  if (side * static_cast<double>(pb.tip.x()) >= 0 || side * static_cast<double>(pb.distal_joint.x()) >= 0)
    return true;
  struct Seg { Vec2 a0, a1, b0, b1; };
  Seg segs[2];
  int n = 0;
  if (joint == 0) segs[n++] = {pa.proximal_joint, pa.distal_joint, pb.proximal_joint, pb.distal_joint};
  segs[n++] = {pa.distal_joint, pa.tip, pb.distal_joint, pb.tip};
  for (int s = 0; s < n; ++s) {
    const double ax = static_cast<double>(segs[s].a0.x()), az = static_cast<double>(segs[s].a0.y());
    const double adx = static_cast<double>(segs[s].a1.x()) - ax, adz = static_cast<double>(segs[s].a1.y()) - az;
    const double bx = static_cast<double>(segs[s].b0.x()), bz = static_cast<double>(segs[s].b0.y());
    const double bdx = static_cast<double>(segs[s].b1.x()) - bx, bdz = static_cast<double>(segs[s].b1.y()) - bz;
    const double la = adx * adx + adz * adz, lb = bdx * bdx + bdz * bdz;
    for (std::size_t i = 0; i < slab_count_; ++i) {
      const double px = slab_x_[i], pz = slab_z_[i];
      const double da = adx * (pz - az) - adz * (px - ax);
      const double db = bdx * (pz - bz) - bdz * (px - bx);
      if ((da > 0) == (db > 0)) continue;
      const double sa = (adx * (px - ax) + adz * (pz - az)) / la;
      const double sb = (bdx * (px - bx) + bdz * (pz - bz)) / lb;
      if ((sa >= 0 && sa <= 1) || (sb >= 0 && sb <= 1)) return true;
    }
  }
  return false;
}

double GripperPlant::sweep(int finger, int joint, double from, double to, double other,
                           StopReason* why) const noexcept {
  double a = from;
  while (a < to) {
    const double b = std::min(to, a + kSweepStep);
    if (crosses(finger, joint, a, b, other)) {
      double lo = a, hi = b;  // no crossing on [a, lo]; a crossing on [a, hi]
      while (hi - lo > 1e-9) {
        const double mid = 0.5 * (lo + hi);
        if (crosses(finger, joint, a, mid, other)) hi = mid;
        else lo = mid;
      }
      // contact or mid-plane? test the mid-plane alone at hi
      const FingerPoints p = finger_points(g_, finger, static_cast<Real>(joint == 0 ? hi : other),
                                           static_cast<Real>(joint == 0 ? other : hi));
      const double side = finger == 0 ? 1.0 : -1.0;
      *why = (side * static_cast<double>(p.tip.x()) >= -1e-9 || side * static_cast<double>(p.distal_joint.x()) >= -1e-9)
                 ? StopReason::kMidPlane
                 : StopReason::kContact;
      return lo;
    }
    a = b;
  }
  *why = StopReason::kLimit;
  return to;
}

void GripperPlant::compute_stops() noexcept {
  const FingerModel& fm = g_.finger;
  for (int f = 0; f < 2; ++f) {
    stop_[f][0] = sweep(f, 0, static_cast<double>(fm.open_proximal), static_cast<double>(fm.proximal_limits.hi),
                        static_cast<double>(fm.open_distal), &reason_[f][0]);
    stop_[f][1] = sweep(f, 1, static_cast<double>(fm.open_distal), static_cast<double>(fm.distal_limits.hi),
                        stop_[f][0], &reason_[f][1]);
  }
}

void GripperPlant::kinematics(int f, double l, double* t1, double* t2, double* tension,
                              double* stretch) const noexcept {
  const FingerModel& fm = g_.finger;
  const TendonModel& tm = g_.tendon;
  const double r1 = static_cast<double>(tm.proximal_pulley_radius), r2 = static_cast<double>(tm.distal_pulley_radius);
  const double o1 = static_cast<double>(fm.open_proximal), o2 = static_cast<double>(fm.open_distal);
  const double lo1 = static_cast<double>(fm.proximal_limits.lo), lo2 = static_cast<double>(fm.distal_limits.lo);
  const double k1 = static_cast<double>(tm.proximal_stiffness), k2 = static_cast<double>(tm.distal_stiffness);
  const double p1 = static_cast<double>(tm.proximal_preload), p2 = static_cast<double>(tm.distal_preload);
  const double L1 = r1 * (stop_[f][0] - o1);
  const double L2 = L1 + r2 * (stop_[f][1] - o2);
  const double tension1_end = (k1 * (stop_[f][0] - lo1) + p1) / r1;
  *stretch = 0;
  if (l <= 0) {
    *t1 = o1; *t2 = o2; *tension = 0;
  } else if (l <= L1) {
    *t1 = o1 + l / r1; *t2 = o2;
    *tension = (k1 * (*t1 - lo1) + p1) / r1 * std::min(1.0, l / kSlackRamp);
  } else if (l <= L2) {
    *t1 = stop_[f][0]; *t2 = o2 + (l - L1) / r2;
    *tension = std::max(tension1_end, (k2 * (*t2 - lo2) + p2) / r2);
  } else {
    *t1 = stop_[f][0]; *t2 = stop_[f][1];
    *stretch = l - L2;
    *tension = std::max(tension1_end, (k2 * (*t2 - lo2) + p2) / r2) + cfg_.tendon_stiffness * *stretch;
  }
}

void GripperPlant::set_current(int f, double amps) noexcept {
  current_[f & 1] = std::max(-cfg_.current_limit, std::min(cfg_.current_limit, amps));
}

void GripperPlant::step(double dt) noexcept {
  const double rs = static_cast<double>(g_.tendon.spool_radius);
  const int n = std::max(1, cfg_.substeps);  // 0 would divide by zero and never integrate
  const double h = dt / n;
  for (int f = 0; f < 2; ++f) {
    for (int s = 0; s < n; ++s) {
      double t1, t2, tension, stretch;
      kinematics(f, rs * phi_[f], &t1, &t2, &tension, &stretch);
      if (stretch > 0) tension += cfg_.tendon_damping * rs * omega_[f];
      tension = std::max(0.0, tension);
      const double torque = cfg_.torque_constant * current_[f] - tension * rs - cfg_.viscous * omega_[f];
      omega_[f] += h * torque / cfg_.motor_inertia;
      phi_[f] += h * omega_[f];
    }
    double stretch;
    kinematics(f, rs * phi_[f], &theta_[f][0], &theta_[f][1], &tension_[f], &stretch);
  }
}

std::uint16_t GripperPlant::encoder_raw(int i) noexcept {
  const double theta = theta_[(i >> 1) & 1][i & 1];
  long c = std::lround(theta / kLsb) + cfg_.mount_offset[i & 3];
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 7;
  rng_ ^= rng_ << 17;
  const double u = static_cast<double>(rng_ >> 11) * (1.0 / 9007199254740992.0);
  if (u < cfg_.noise_probability * 0.5) c -= 1;
  else if (u < cfg_.noise_probability) c += 1;
  c %= static_cast<long>(SGP_ENCODER_COUNTS);
  if (c < 0) c += SGP_ENCODER_COUNTS;
  return static_cast<std::uint16_t>(c);
}

hal::Status PlantMotor::driver_set_current(float amps) noexcept {
  p_.set_current(f_, static_cast<double>(amps));
  return hal::Status::kOk;
}

hal::Status PlantMotor::driver_disable() noexcept {
  p_.set_current(f_, 0.0);
  return hal::Status::kOk;
}

hal::Status PlantMotor::driver_read(hal::MotorReading* out) noexcept {
  out->spool_angle_rad = static_cast<float>(p_.spool_angle(f_));
  out->spool_velocity_rad_s = static_cast<float>(p_.spool_velocity(f_));
  out->current_a = static_cast<float>(p_.current(f_));
  out->temperature_c = 30.0f;
  out->supply_v = 24.0f;
  return hal::Status::kOk;
}

hal::Status PlantEncoders::driver_read(hal::EncoderSample* out) noexcept {
  for (int i = 0; i < hal::kEncoderCount; ++i) {
    const std::uint16_t raw = p_.encoder_raw(i);
    if (!stuck_[i] || !have_[i]) held_[i] = raw;
    have_[i] = true;
    out->raw[i] = held_[i];
    out->flags[i] = magnet_low_[i] ? static_cast<std::uint8_t>(SGP_ENC_MAGNET_LOW) : 0;
  }
  return hal::Status::kOk;
}

}  // namespace mock
}  // namespace slicegrasp
