// pool.cpp — sphere, cylinder and circle samplers.
#include "slicegrasp/pool.hpp"

#include <cmath>
#include <limits>

namespace slicegrasp {
namespace {

constexpr Real kPi = Real(3.14159265358979323846);

// v rounded to a whole count of at least 1, as a Real (so a pool of 1e150
// candidates is a number, not an overflowing cast) and as a size_t (for the
// samplers' loops, which run only once the count is known to fit).
Real real_count(Real v) noexcept {
  const Real r = std::round(v);
  return r < Real(1) ? Real(1) : r;
}
std::size_t round_count(Real v) noexcept { return static_cast<std::size_t>(real_count(v)); }

// The sphere sampler's latitude rings: ring i of 0..n sits at the polar angle
// ring_phi(i, n) and holds ring_size(phi, step) approaches per roll.
Real ring_phi(std::size_t i, std::size_t n) noexcept {
  return kPi * static_cast<Real>(i) / static_cast<Real>(n);
}
Real ring_size(Real phi, Real step) noexcept { return real_count(Real(2) * kPi * std::sin(phi) / step); }

// How far the object reaches from `centre` along the unit direction `u`: the
// support of the principal extents' box (extent_lo/hi about o.centroid),
// capped by `cap` (the bounding sphere's or cylinder's radius, which is
// tighter for a round object seen along a diagonal of its box).
Real support_along(const ObjectFrame& o, const Vec3& centre, const Vec3& u, Real cap) noexcept {
  const Vec3 ul = o.axes.transpose() * u;
  const Vec3 off = o.axes.transpose() * (centre - o.centroid);
  Real s = 0;
  for (int i = 0; i < 3; ++i) s += std::max(ul(i) * (o.extent_lo(i) - off(i)), ul(i) * (o.extent_hi(i) - off(i)));
  return std::min(cap, s);
}

// How a sampler places the palm: at `dist` from the centre, advancing up to
// `max_adv` (or held there when `fixed`). Where the object is narrower across
// the fingers (its reach along +x plus along -x) than `twin_below` (m;
// infinite: always), a pinch twin follows: the same pose held at
// pinch_standoff() of the larger of the two reaches, provided the object then
// stays ahead of the gripper's front over its x-range (it reaches less than
// standoff - front toward the palm; Emitter::front_height()).
struct Placement {
  Real dist = 0;
  Real max_adv = 0;
  bool fixed = false;
  Real twin_below = 0;
  Real cap = 0;  // bound of the half-width (half_width_along())
};

struct Emitter {
  Span<GraspCandidate> out;
  std::size_t n = 0;
  const GripperModel* g;
  const ObjectFrame* o;
  Real open_height;   // the furthest z of the open fingers (and the knuckle tops)
  Real open_inner_x;  // the smallest |x| of the open fingers' joints and tips

  // Height of the gripper's front over |x| <= r: the knuckle tops where the
  // open fingers stay outside that range, else the open fingers' top.
  Real front_height(Real r) const noexcept {
    return open_inner_x > r ? g->finger.knuckle_height : open_height;
  }

  void emit(const Mat3& R, const Vec3& centre, const Placement& pl, Sampler s) noexcept {
    put(R, centre - R.col(2) * pl.dist, pl.max_adv, pl.fixed, false, s);
    if (pl.twin_below > Real(0)) {
      const Vec3 x = R.col(0), z = R.col(2);
      const Real plus = support_along(*o, centre, x, pl.cap), minus = support_along(*o, centre, -x, pl.cap);
      if (!(plus + minus < pl.twin_below)) return;
      const Real r = std::max(plus, minus);
      const Real d = pinch_standoff(*g, r);
      if (support_along(*o, centre, -z, pl.cap) < d - front_height(r)) {
        put(R, centre - z * d, 0, true, true, s);
      }
    }
  }

  void put(const Mat3& R, const Vec3& t, Real max_advance, bool fixed, bool twin, Sampler s) noexcept {
    if (n < out.size) {
      GraspCandidate& c = out[n];
      c.start.R = R;
      c.start.t = t;
      c.theta1_open = g->finger.open_proximal;
      c.theta2_open = g->finger.open_distal;
      c.max_advance = fixed ? Real(0) : std::max(Real(0), max_advance);
      c.fixed_standoff = fixed;
      c.pinch_twin = twin;
      c.sampler = s;
      c.index = static_cast<std::uint16_t>(n);
    }
    ++n;
  }
};

// Rotation with z = approach, x = roll-0 direction rotated by `roll` about z.
Mat3 frame_from(const Vec3& z, const Vec3& x0, Real roll) noexcept {
  const Vec3 y0 = z.cross(x0);
  const Vec3 x = std::cos(roll) * x0 + std::sin(roll) * y0;
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

Vec3 least_aligned_perp(const Mat3& axes, const Vec3& z) noexcept {
  int best = 0;
  Real best_dot = std::abs(axes.col(0).dot(z));
  for (int i = 1; i < 3; ++i) {
    const Real d = std::abs(axes.col(i).dot(z));
    if (d < best_dot - Real(1e-9)) {
      best = i;
      best_dot = d;
    }
  }
  const Vec3 a = axes.col(best);
  return (a - a.dot(z) * z).normalized();
}

// The samplers' candidate counts in closed form (in Real, so a pool of 1e150
// candidates is a number, not a loop of that length). They share the loops'
// own expressions, so they agree with em.n exactly for every pool that fits.
// More latitude rings than this (each holds >= 1 candidate) cannot fit the
// 65,535 a pool may hold: the count is then the sphere's area over step^2 (an
// estimate, for the message), with no loop of a million sin() calls.
constexpr Real kRingLimit = Real(65536);

Real sphere_count(Real step, std::uint32_t rolls) noexcept {
  const Real N = real_count(kPi / step);
  if (!(N <= kRingLimit)) {
    return std::max(N + 1, Real(4) * kPi / step / step) * static_cast<Real>(rolls);
  }
  const std::size_t n = static_cast<std::size_t>(N);
  Real total = 0;
  for (std::size_t i = 0; i <= n; ++i) total += ring_size(ring_phi(i, n), step);
  return total * static_cast<Real>(rolls);
}

Real cylinder_stations(const ObjectFrame& o, const GripperModel& g, Real axial_step) noexcept {
  const Real margin = g.finger.link_width * Real(0.5);
  const Real usable = o.extent_hi.x() - o.extent_lo.x() - Real(2) * margin;
  return usable > Real(0) ? std::floor(usable / axial_step + Real(1e-6)) + 1 : Real(1);
}

Real cylinder_count(const ObjectFrame& o, const GripperModel& g, Real step, Real axial_step) noexcept {
  return real_count(Real(2) * kPi / step) * cylinder_stations(o, g, axial_step);
}

void sphere(Emitter& em, const ObjectFrame& o, Real step, std::uint32_t rolls,
            const Placement& pl) noexcept {
  const std::size_t N = round_count(kPi / step);
  for (std::size_t i = 0; i <= N; ++i) {
    const Real phi = ring_phi(i, N);
    const std::size_t M = static_cast<std::size_t>(ring_size(phi, step));
    for (std::size_t j = 0; j < M; ++j) {
      const Real a = Real(2) * kPi * static_cast<Real>(j) / static_cast<Real>(M);
      const Vec3 u = o.axes * Vec3(std::sin(phi) * std::cos(a), std::sin(phi) * std::sin(a),
                                   std::cos(phi));
      const Vec3 z = -u.normalized();
      const Vec3 x0 = least_aligned_perp(o.axes, z);
      for (std::uint32_t r = 0; r < rolls; ++r) {
        const Real roll = kPi * static_cast<Real>(r) / static_cast<Real>(rolls);
        em.emit(frame_from(z, x0, roll), o.centroid, pl, Sampler::kSphere);
      }
    }
  }
}

void cylinder(Emitter& em, const ObjectFrame& o, Real step, Real axial_step,
              const Placement& pl) noexcept {
  const std::size_t A = round_count(Real(2) * kPi / step);
  // The 1e-6 (in cylinder_stations()) keeps a length that is a whole number of steps (220 mm stored as
  // 0.21999999 m) from losing its last station to rounding.
  const std::size_t S = static_cast<std::size_t>(cylinder_stations(o, *em.g, axial_step));
  const Real mid = Real(0.5) * (o.extent_hi.x() + o.extent_lo.x());
  const Vec3 e1 = o.axes.col(0), e2 = o.axes.col(1), e3 = o.axes.col(2);
  for (std::size_t k = 0; k < S; ++k) {
    const Real s = mid + (static_cast<Real>(k) - Real(0.5) * static_cast<Real>(S - 1)) * axial_step;
    const Vec3 axis_point = o.centroid + s * e1;
    for (std::size_t j = 0; j < A; ++j) {
      const Real a = Real(2) * kPi * static_cast<Real>(j) / static_cast<Real>(A);
      const Vec3 u = std::cos(a) * e2 + std::sin(a) * e3;
      const Vec3 z = -u;
      Mat3 R;
      R.col(1) = e1;
      R.col(2) = z;
      R.col(0) = e1.cross(z);
      em.emit(R, axis_point, pl, Sampler::kCylinder);
    }
  }
}

void circle(Emitter& em, const ObjectFrame& o, Real step, const Placement& pl) noexcept {
  const std::size_t C = round_count(Real(2) * kPi / step);
  const Vec3 e1 = o.axes.col(0), e2 = o.axes.col(1), e3 = o.axes.col(2);
  for (std::size_t j = 0; j < C; ++j) {
    const Real a = Real(2) * kPi * static_cast<Real>(j) / static_cast<Real>(C);
    const Vec3 z = -(std::cos(a) * e1 + std::sin(a) * e2);
    Mat3 R;
    R.col(0) = e3;
    R.col(2) = z;
    R.col(1) = z.cross(e3);
    em.emit(R, o.centroid, pl, Sampler::kCircle);
  }
}

bool valid_step(Real s) noexcept { return std::isfinite(s) && s > Real(0) && s <= kPi; }

}  // namespace

const char* to_string(Sampler s) noexcept {
  switch (s) {
    case Sampler::kSphere: return "sphere";
    case Sampler::kCylinder: return "cylinder";
    case Sampler::kCircle: return "circle";
  }
  return "unknown";
}

Status generate_pool(const ObjectFrame& object, const GripperModel& gripper,
                     const PoolParams& p, Span<GraspCandidate> out, std::size_t* count) noexcept {
  if (count != nullptr) *count = 0;
  if (!ok(gripper.validate())) return Status::kInvalidArgument;
  if (!valid_step(p.sphere_step) || !valid_step(p.cylinder_step) || !valid_step(p.circle_step) ||
      p.sphere_rolls < 1 || !(p.small_rate_factor >= Real(1)) ||
      !std::isfinite(p.small_rate_factor) || !(p.cylinder_axial_step > Real(0)) ||
      !std::isfinite(p.cylinder_axial_step) || !(p.clearance >= Real(0)) ||
      !std::isfinite(p.clearance) || !(p.standoff >= Real(0)) || !std::isfinite(p.standoff) ||
      !std::isfinite(p.cylinder_axial_step * p.small_rate_factor)) {
    return Status::kInvalidArgument;
  }
  // A frame with NaN or infinite parts (not one analyse_object() returns) gave kOk with NaN poses.
  // Axes that are no rotation (scaled, singular, mirrored) were copied into
  // every candidate's R: kOk with poses find_contacts() then refused.
  if (!object.centroid.allFinite() || !is_rotation(object.axes) || !object.extent_lo.allFinite() ||
      !object.extent_hi.allFinite() || !(object.rho >= Real(0)) || !std::isfinite(object.rho) ||
      !std::isfinite(object.radius_about_e1) || !std::isfinite(object.radius_about_e3)) {
    return Status::kInvalidArgument;
  }
  const FingerModel& f = gripper.finger;
  // Height of the open fingers ahead of the palm face (the furthest z of J1, J2, tip).
  const FingerPoints open = finger_points(gripper, 0, f.open_proximal, f.open_distal);
  const Real open_height =
      std::max(f.knuckle_height, std::max(open.distal_joint.y(), open.tip.y()));
  const Real open_inner_x = std::min(std::abs(open.proximal_joint.x()),
                                     std::min(std::abs(open.distal_joint.x()), std::abs(open.tip.x())));
  Emitter em{out, 0, &gripper, &object, open_height, open_inner_x};
  const Real back = p.clearance + open_height;
  const Real k = p.small_rate_factor;
  const Real small_sphere = std::min(kPi, p.sphere_step * k), small_cyl = std::min(kPi, p.cylinder_step * k);
  // The size first: the samplers run only for a pool that fits.
  Real need = 0;
  switch (object.cls) {
    case ObjectClass::k3DLarge: need = sphere_count(p.sphere_step, p.sphere_rolls); break;
    case ObjectClass::k1D: need = cylinder_count(object, gripper, p.cylinder_step, p.cylinder_axial_step); break;
    case ObjectClass::k2D: need = real_count(Real(2) * kPi / p.circle_step); break;
    case ObjectClass::k3DSmall:
      need = sphere_count(small_sphere, p.sphere_rolls) +
             cylinder_count(object, gripper, small_cyl, p.cylinder_axial_step * k);
      break;
    default: return Status::kInvalidArgument;
  }
  // Pinch twins (Placement) are known only per candidate: a pool that fits
  // 65,535 without them runs the samplers, which count past out.size without
  // writing, so *count is exact; a larger one reports the count without them.
  if (!(need <= Real(0xFFFFu))) {
    if (count != nullptr) {
      // saturated where size_t (32 bits on a Cortex-M) cannot hold it, and above 1e18
      const Real cap = std::min(Real(1e18), static_cast<Real>(std::numeric_limits<std::size_t>::max()) * Real(0.5));
      *count = need < cap ? static_cast<std::size_t>(need) : std::numeric_limits<std::size_t>::max();
    }
    return Status::kCapacityExceeded;
  }

  const Real twin_below = p.pinch_twins ? palm_grasp_min_width(gripper) : Real(0);
  switch (object.cls) {
    case ObjectClass::k3DLarge: {
      Placement pl;
      pl.dist = pl.max_adv = object.rho + back;
      pl.twin_below = twin_below;
      pl.cap = object.rho;
      sphere(em, object, p.sphere_step, p.sphere_rolls, pl);
      break;
    }
    case ObjectClass::k1D: {
      Placement pl;
      pl.dist = pl.max_adv = object.radius_about_e1 + back;
      pl.twin_below = twin_below;
      pl.cap = object.radius_about_e1;
      cylinder(em, object, p.cylinder_step, p.cylinder_axial_step, pl);
      break;
    }
    case ObjectClass::k2D: {
      Placement pl;
      pl.dist = pl.max_adv = object.radius_about_e3 + back;
      pl.twin_below = twin_below;
      pl.cap = object.rho;
      circle(em, object, p.circle_step, pl);
      break;
    }
    case ObjectClass::k3DSmall: {
      Placement pl;
      pl.dist = p.standoff > Real(0) ? p.standoff : f.knuckle_height + f.proximal_length;
      pl.fixed = true;
      // With the automatic standoff, every candidate also gets its pinch twin.
      pl.twin_below = p.standoff > Real(0) || !p.pinch_twins ? Real(0) : std::numeric_limits<Real>::infinity();
      pl.cap = object.rho;
      sphere(em, object, small_sphere, p.sphere_rolls, pl);
      pl.cap = object.radius_about_e1;
      cylinder(em, object, small_cyl, p.cylinder_axial_step * k, pl);
      break;
    }
  }
  if (count != nullptr) *count = em.n;
  if (em.n > out.size || em.n > 0xFFFFu) return Status::kCapacityExceeded;
  return Status::kOk;
}

}  // namespace slicegrasp
