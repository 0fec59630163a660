// slicegrasp/wrench.hpp — contact wrenches: friction cones and the torque scale.
//
// Why it exists: the grasp quality of section III-C is measured in the space of
// wrenches the contacts can apply. This header turns contacts (position,
// outward normal) into the 6-D wrench points whose convex hull is the grasp
// wrench space.
//
// Conventions (GraspIt!'s, as the paper asks):
//  * The force at a contact pushes into the object: n_in = -normal.
//  * Friction cone (point contact with friction): m edges
//      f_j = (n_in + mu (cos t_j u + sin t_j v)) / sqrt(1 + mu^2),  t_j = 2 pi j / m,
//    u, v an orthonormal basis of the tangent plane; every edge has unit length
//    and the cone's half-angle is atan(mu).
//  * Wrench of an edge: w = (f, (d x f) / rho), d = contact - centre of gravity,
//    rho = the largest distance from the centre of gravity to any object point,
//    so |torque part| <= |force part| = 1 for contacts on the object.
//  * Soft finger (optional): two more edges per contact carry the torsional
//    friction about the normal, w = (n_in, (d x n_in +- gamma n_in) / rho), where
//    gamma (m) is the torsional friction moment per unit normal force
//    (mu times the radius of the contact patch). Two soft contacts can then
//    resist a torque about the line joining them; two point contacts cannot.
// Units: forces are dimensionless (unit normal force), torques are divided by
// rho (m), so every wrench coordinate is dimensionless.
#pragma once

#include "slicegrasp/config.hpp"
#include "slicegrasp/types.hpp"

namespace slicegrasp {

/// A 6-D wrench (force; scaled torque).
using Wrench = Eigen::Matrix<Real, 6, 1>;

enum class ContactModel : std::uint8_t {
  kPointWithFriction = 0,  ///< the paper's model
  kSoftFinger = 1,         ///< adds two torsional-friction edges per contact
};
const char* to_string(ContactModel m) noexcept;

/// The largest friction coefficient accepted: far above any real pair of
/// materials (rubber on rubber is about 1-2), and small enough that 1 + mu^2
/// and mu * torsion_radius stay finite in float.
inline constexpr Real kMaxFriction = Real(1e6);

struct FrictionParams {
  Real mu = Real(0.5);             ///< Coulomb friction coefficient, in (0, kMaxFriction]
  std::uint32_t cone_edges = 8;    ///< m, 3..kMaxConeEdges (32 unless configured lower)
  ContactModel model = ContactModel::kPointWithFriction;
  Real torsion_radius = Real(0.005);  ///< m; gamma = mu * torsion_radius (soft finger)
};

/// Wrenches one contact contributes: cone_edges (+2 for a soft finger).
constexpr std::size_t wrenches_per_contact(const FrictionParams& p) noexcept {
  return p.cone_edges + (p.model == ContactModel::kSoftFinger ? 2u : 0u);
}

/// True when contact_wrenches() accepts `p`: mu in (0, kMaxFriction],
/// cone_edges in 3..kMaxConeEdges, torsion_radius finite and >= 0, and a model
/// that is a ContactModel value.
bool valid_friction(const FrictionParams& p) noexcept;

/// Writes the wrenches of one contact at `position` with outward unit `normal`
/// (object frame) into out[0 .. wrenches_per_contact(p)). `cog` and `rho` as in
/// the header comment. The normal need not be unit length (it is normalized,
/// safely for any finite size). Errors: kInvalidArgument (mu outside
/// (0, kMaxFriction], edges outside 3..kMaxConeEdges, rho <= 0, a non-finite or
/// zero normal, a model that is no ContactModel value; or finite inputs whose
/// wrenches could leave the type: (4 |position - cog|max + mu torsion_radius)
/// / rho not finite, e.g. position - cog beyond it, a subnormal rho whose
/// inverse overflows, mu * torsion_radius overflowing), kCapacityExceeded (out
/// too small). On an error out is untouched.
Status contact_wrenches(const Vec3& position, const Vec3& normal, const Vec3& cog, Real rho,
                        const FrictionParams& p, Span<Wrench> out) noexcept;

}  // namespace slicegrasp
