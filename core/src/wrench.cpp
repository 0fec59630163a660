// wrench.cpp — friction-cone edges and their wrenches.
#include "slicegrasp/wrench.hpp"

#include <cmath>

namespace slicegrasp {

const char* to_string(ContactModel m) noexcept {
  switch (m) {
    case ContactModel::kPointWithFriction: return "point-with-friction";
    case ContactModel::kSoftFinger: return "soft-finger";
  }
  return "unknown";
}

bool valid_friction(const FrictionParams& p) noexcept {
  return p.mu > Real(0) && p.mu <= kMaxFriction && p.cone_edges >= 3 && p.cone_edges <= kMaxConeEdges &&
         p.torsion_radius >= Real(0) && std::isfinite(p.torsion_radius) &&
         (p.model == ContactModel::kPointWithFriction || p.model == ContactModel::kSoftFinger);
}

Status contact_wrenches(const Vec3& position, const Vec3& normal, const Vec3& cog, Real rho,
                        const FrictionParams& p, Span<Wrench> out) noexcept {
  if (!valid_friction(p) || !(rho > Real(0)) || !std::isfinite(rho) || !position.allFinite() ||
      !has_direction(normal) || !cog.allFinite()) {
    return Status::kInvalidArgument;
  }
  const std::size_t need = wrenches_per_contact(p);
  if (out.size < need) return Status::kCapacityExceeded;
  const Vec3 n_in = -unit_direction(normal);  // |n| of a normal of 1e300 would overflow
  const Vec3 u = n_in.unitOrthogonal();
  const Vec3 v = n_in.cross(u);
  const Vec3 d = position - cog;
  const Real inv_rho = Real(1) / rho;
  const Real gamma = p.model == ContactModel::kSoftFinger ? p.mu * p.torsion_radius : Real(0);
  // Finite inputs can still give a wrench beyond the type: position - cog of
  // two coordinates near the maximum, 1 / rho of a subnormal rho, or
  // mu * torsion_radius for a radius near the maximum (the hull would take
  // the inf as a point). A torque coordinate is at most (2 |d|max |f|max +
  // gamma) / rho with |f|max = 1; the factor 4 covers the rounding, so this
  // bound finite keeps every wrench finite (0 * inf, a subnormal rho with
  // d = 0, is NaN and refused too).
  if (!std::isfinite((Real(4) * d.cwiseAbs().maxCoeff() + gamma) * inv_rho)) return Status::kInvalidArgument;
  const Real scale = Real(1) / std::sqrt(Real(1) + p.mu * p.mu);
  constexpr Real kTwoPi = Real(6.283185307179586476925);
  for (std::uint32_t j = 0; j < p.cone_edges; ++j) {
    const Real t = kTwoPi * static_cast<Real>(j) / static_cast<Real>(p.cone_edges);
    const Vec3 f = (n_in + p.mu * (std::cos(t) * u + std::sin(t) * v)) * scale;
    out[j].head<3>() = f;
    out[j].tail<3>() = d.cross(f) * inv_rho;
  }
  if (p.model == ContactModel::kSoftFinger) {
    for (int s = 0; s < 2; ++s) {
      Wrench& w = out[p.cone_edges + static_cast<std::size_t>(s)];
      w.head<3>() = n_in;
      w.tail<3>() = (d.cross(n_in) + (s == 0 ? gamma : -gamma) * n_in) * inv_rho;
    }
  }
  return Status::kOk;
}

}  // namespace slicegrasp
