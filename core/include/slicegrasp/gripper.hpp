// slicegrasp/gripper.hpp — the two-finger, tendon-driven underactuated gripper.
//
// Why it exists: the planner needs the gripper's geometry (for the slicing
// contact search), its joint limits, and its tendon (for the closing order and,
// later, the motor command). One plain struct holds all of it.
//
// Gripper frame G (right-handed, origin at the palm centre, on the palm face):
//   z  approach direction, from the palm toward the object;
//   x  across the fingers: finger 0's knuckle sits at x = -finger_spacing/2,
//      finger 1's at x = +finger_spacing/2; each finger closes toward x = 0;
//   y  = z × x, normal of the finger plane. Both fingers flex in the plane y = 0
//      (the "finger plane"); every link spans |y| <= link_width/2.
// Joint angles: theta1 (proximal, knuckle-proximal joint) and theta2 (distal,
// proximal-distal joint, relative to the proximal link). theta = 0 is a straight
// finger pointing along +z; positive angles close the finger toward x = 0.
//
// Units: metres, radians, newton-metres per radian, newtons.
#pragma once

#include <type_traits>

#include "slicegrasp/types.hpp"

namespace slicegrasp {

/// Closed interval of a joint, radians. Precondition: lo <= hi.
struct JointLimits {
  Real lo = Real(0);
  Real hi = Real(0);
  /// lo <= theta <= hi, radians; false for NaN. T is Real, or double for host
  /// code that holds angles in double (compared in T, so a double just past
  /// hi is outside even when Real is float).
  template <class T>
  constexpr bool contains(T theta) const noexcept {
    static_assert(std::is_floating_point<T>::value, "an angle in radians: float or double");
    return theta >= static_cast<T>(lo) && theta <= static_cast<T>(hi);
  }
};

/// One finger (both fingers are identical, mirrored about x = 0).
struct FingerModel {
  Real knuckle_height = Real(0);   ///< palm face to proximal joint along z, m
  Real knuckle_width = Real(0);    ///< extent of the knuckle block along x, m
  Real proximal_length = Real(0);  ///< proximal joint to distal joint, m
  Real distal_length = Real(0);    ///< distal joint to fingertip, m
  Real link_width = Real(0);       ///< extent of every link along y, m (slab width)
  Real proximal_thickness = Real(0);  ///< extent across the link in the finger plane, m
  Real distal_thickness = Real(0);    ///< (used by the mesh refinement, not the slice model)
  JointLimits proximal_limits;     ///< theta1, rad
  JointLimits distal_limits;       ///< theta2, rad
  Real open_proximal = Real(0);    ///< theta1 of the open finger before closing, rad
  Real open_distal = Real(0);      ///< theta2 of the open finger before closing, rad
};

/// The single tendon of one finger and the joint springs that open it.
/// The closing order of the paper needs tau1 > tau2 for the tendon (r1 > r2)
/// and k2/k1 > 1 for the springs; validate() checks both.
struct TendonModel {
  Real proximal_pulley_radius = Real(0);  ///< r1, m (tendon moment arm at joint 1)
  Real distal_pulley_radius = Real(0);    ///< r2, m (moment arm at joint 2), r2 < r1
  Real proximal_stiffness = Real(0);      ///< k1, N·m/rad
  Real distal_stiffness = Real(0);        ///< k2, N·m/rad, k2 > k1
  Real proximal_preload = Real(0);        ///< spring torque at theta1 = lo, N·m
  Real distal_preload = Real(0);          ///< spring torque at theta2 = lo, N·m
  Real spool_radius = Real(0);            ///< motor spool radius, m
};

/// The whole gripper.
struct GripperModel {
  Real palm_width = Real(0);       ///< extent of the palm along x, m
  Real palm_depth = Real(0);       ///< extent of the palm along y, m
  Real palm_thickness = Real(0);   ///< extent of the palm along -z behind the face, m
  Real finger_spacing = Real(0);   ///< distance between the two knuckle axes along x, m
  FingerModel finger;              ///< both fingers
  TendonModel tendon;              ///< both tendons

  /// kOk when every value is finite, every length is positive except
  /// palm_thickness, knuckle_height and the two link thicknesses (>= 0),
  /// the preloads are >= 0, each joint's limits are ordered (lo <= hi) and at
  /// most pi apart, the open pose lies inside the limits, r1 > r2 > 0, k2 > k1 > 0, the palm
  /// is at least as wide as the knuckles, and the tendon command at the joint
  /// limits is finite (tendon.hpp: r1 s1 + r2 s2 over the spool radius, and
  /// (preload_j + k_j s_j) / r_j, with s_j = hi_j - lo_j), so tendon_command()
  /// gives finite values for every angle inside the limits. Otherwise
  /// kInvalidArgument and, if `why` is not null, *why names the offending field.
  Status validate(const char** why = nullptr) const noexcept;

  /// Largest distance from the proximal joint that a finger can reach, m.
  Real finger_reach() const noexcept { return finger.proximal_length + finger.distal_length; }
};

/// The built-in gripper, close to the paper's (Sainul et al., ref. [15]):
/// a palm 100 mm wide and 24 mm deep; knuckles 20 mm high, 16 mm wide, 70 mm
/// apart; proximal link 50 mm and distal link 40 mm long, 20 mm wide, 12 / 10 mm
/// thick; joints -20..90 degrees (proximal) and 0..100 degrees (distal), open at
/// -20 / 0 degrees (fingers splayed so the open hand clears a 130 mm object);
/// pulleys r1 = 8 mm > r2 = 5 mm (tau1 > tau2); springs k1 = 0.02, k2 = 0.05
/// N·m/rad (k2/k1 = 2.5 > 1), preloads 0.005 / 0.01 N·m; spool radius 6 mm.
/// Why these numbers: the paper's Table 1 objects (bottle, apple, mug, phone,
/// toy car) are 40-90 mm across; a 70 mm knuckle spacing with 90 mm fingers
/// wraps a 90 mm apple. The paper gives no dimensions, so these are the design
/// values of a gripper of that size.
/// Limit: with the palm on the object (3-D large, 1-D), the straight fingers
/// meet at the mid-plane (theta1 = asin(35 / 90) = 22.9 degrees) before they
/// reach a cylinder or sphere narrower than 2 (35 cos 22.9 + 20 sin 22.9) /
/// (1 + sin 22.9) = 57.6 mm (palm_grasp_min_width()), and at the 3-D small
/// class's 70 mm standoff the fingertips pass a 20 mm object. The pool
/// therefore adds pinch twins (pool.hpp) held at pinch_standoff(). Measured
/// with `slicegrasp plan --no-refine` on UV spheres and 200 mm cylinders:
/// without the twins, spheres of 10-24 mm and 42-56 mm and cylinders of 10-55
/// mm got no grasp; with them every sphere from 10 to 90 mm and every cylinder
/// from 16 to 70 mm does (a 10 mm rod reaches force closure, but below the
/// default epsilon threshold).
GripperModel default_gripper() noexcept;

/// Narrowest sphere or cylinder (diameter, m) the fingers reach with the palm
/// on it, from the straight fingers' closing in the finger plane (closed form):
/// with a = finger_spacing / 2, h = knuckle_height and theta* the smaller of
/// asin(a / finger_reach()) (where the two fingertips meet at x = 0; pi/2 when
/// a >= reach) and the proximal upper limit (but at least -85 degrees), a
/// straight finger at theta* is
/// tangent to the disc of radius r = (a cos theta* + h sin theta*) / (1 +
/// sin theta*) resting on the palm; the result is 2 r. It describes a touch
/// only when that tangent point lies on the finger (ahead of the knuckle);
/// it ignores the distal joint's own closing, so it can overstate the width
/// for a gripper whose proximal limit stops the finger first. Narrower objects are
/// passed by the closing fingers, so the planner pinches them at a standoff
/// instead (pca.hpp, pool.hpp). Default gripper: 57.6 mm. Precondition:
/// g.validate() is kOk (otherwise the value is meaningless).
Real palm_grasp_min_width(const GripperModel& g) noexcept;

/// Palm-to-centre distance (m, along z) at which the straight closing fingers
/// first touch a sphere or cylinder of radius `half_width` (m, across the
/// fingers) with their distal links: the touch point lies t = L - r from the
/// knuckle (L = finger_reach()), but no nearer than the distal link's middle,
/// at the angle theta = asin(a / sqrt(t^2 + r^2)) - atan2(r, t), clamped to
/// [open_proximal, proximal upper limit] (where it clamps, the distance below
/// no longer puts the touch at t), and the distance is h + t cos theta - r sin theta
/// (a, h as above). Where a >= sqrt(t^2 + r^2) no straight finger reaches the
/// mid-plane and the result is h + proximal_length (the object's centre at the
/// straight finger's distal joint). Default gripper, by object width 2 r:
/// 10 mm -> 97.6 mm, 20 mm -> 92.6 mm, 40 mm -> 83.8 mm, 56 mm -> 86.8 mm (not
/// monotone: the touch point stops moving at the distal link's middle).
/// Preconditions: g.validate() is kOk, half_width >= 0 and finite (a negative
/// or NaN half-width is treated as 0).
Real pinch_standoff(const GripperModel& g, Real half_width) noexcept;

/// Pose of the gripper: R's columns are the x, y, z axes of G in the object
/// frame (orthonormal, det +1), t the palm centre in the object frame.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  /// Object-frame point of a gripper-frame point.
  Vec3 to_object(const Vec3& g) const noexcept { return R * g + t; }
  /// Gripper-frame point of an object-frame point.
  Vec3 to_gripper(const Vec3& p) const noexcept { return R.transpose() * (p - t); }
};

/// Planar forward kinematics of finger `f` (0 or 1) in the finger plane,
/// gripper-frame (x, z) coordinates, metres.
struct FingerPoints {
  Vec2 proximal_joint;  ///< J1
  Vec2 distal_joint;    ///< J2
  Vec2 tip;             ///< fingertip
};
FingerPoints finger_points(const GripperModel& g, int f, Real theta1, Real theta2) noexcept;

}  // namespace slicegrasp
