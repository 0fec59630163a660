// quality.cpp — wrenches of a grasp, their hull, and eq. (4).
#include "slicegrasp/quality.hpp"

#include <cmath>

namespace slicegrasp {

const char* to_string(QualityMetric m) noexcept {
  switch (m) {
    case QualityMetric::kEpsilon: return "epsilon";
    case QualityMetric::kVolume: return "volume";
  }
  return "unknown";
}

bool valid_quality(const QualityParams& p) noexcept {
  return valid_friction(p.friction) && p.epsilon_threshold >= Real(0) && std::isfinite(p.epsilon_threshold) &&
         !std::isnan(p.rank_above) && (p.metric == QualityMetric::kEpsilon || p.metric == QualityMetric::kVolume);
}

Status evaluate_grasp(const GraspContacts& grasp, const Vec3& cog, Real rho,
                      const QualityParams& params, HullBase& hull, Span<Wrench> scratch,
                      GraspQuality* out) noexcept {
  // The friction too, before the contacts: a grasp with none never reached
  // contact_wrenches(), so a NaN mu gave kOk.
  if (out == nullptr || !valid_quality(params) || !(rho > Real(0)) || !std::isfinite(rho) || !cog.allFinite() ||
      grasp.num_contacts > kMaxContactsPerGrasp) {
    return Status::kInvalidArgument;
  }
  *out = GraspQuality{};
  const std::size_t per = wrenches_per_contact(params.friction);
  std::size_t nw = 0;
  Vec3 centre = Vec3::Zero();
  for (std::size_t i = 0; i < grasp.num_contacts; ++i) {
    const Contact& c = grasp.contacts[i];
    if (nw + per > scratch.size) return Status::kCapacityExceeded;
    const Status s = contact_wrenches(c.position, c.normal, cog, rho, params.friction,
                                      Span<Wrench>(scratch.data + nw, per));
    if (!ok(s)) return s;
    nw += per;
    centre += c.position;
  }
  centre = grasp.num_contacts > 0 ? Vec3(centre / Real(grasp.num_contacts)) : cog;
  if (!centre.allFinite()) {
    // The sum of positions near the maximum overflowed although their mean
    // fits: the mean of the offsets from cog instead (each finite: the
    // wrenches were), only then, so the usual centre keeps its rounding.
    Vec3 mean_offset = Vec3::Zero();
    for (std::size_t i = 0; i < grasp.num_contacts; ++i) {
      mean_offset += (grasp.contacts[i].position - cog) / Real(grasp.num_contacts);
    }
    centre = cog + mean_offset;
  }
  out->grasp_centre = centre;
  // norm() squares the coordinates: contacts near 1e200 overflowed it to inf
  // although d itself is small for a large rho. stableNorm() scales first;
  // it runs only then, so the usual answer keeps norm()'s rounding.
  const Vec3 off = centre - cog;
  Real dist = off.norm();
  if (!std::isfinite(dist)) dist = off.stableNorm();
  out->d = dist / rho;
  // Not reached after the wrench checks (each |position - cog| / rho is
  // finite, so their mean's is); kept so no caller ever reads an infinite d.
  if (!std::isfinite(out->d) || !centre.allFinite()) return Status::kInvalidArgument;
  out->wrenches = static_cast<std::uint32_t>(nw);
  HullResult h;
  // Epsilon alone needs only the support-point inner hull; the volume needs all of it.
  const Span<const Wrench> ws(scratch.data, nw);
  HullParams hp = params.hull;
  hp.stop_below = params.rank_above - Real(1) / (Real(1) + out->d);
  hp.decide_at = params.epsilon_threshold;
  const Status hs = params.metric == QualityMetric::kEpsilon ? hull.epsilon(ws, hp, &h)
                                                             : hull.compute(ws, params.hull, &h);
  if (!ok(hs)) return hs;
  out->rank = h.rank;
  out->hull_joggle = h.joggle;
  out->force_closure = h.force_closure;
  out->epsilon = h.epsilon;
  out->epsilon_exact = h.epsilon_exact;
  out->epsilon_upper = h.epsilon_upper;
  out->weakest = h.upper_direction;
  out->volume = h.volume;
  out->volume_valid = h.volume_valid;
  out->volume_normalised = h.force_closure ? h.volume / kWrenchVolumeRef : Real(0);
  const Real x = params.metric == QualityMetric::kEpsilon ? out->epsilon : out->volume_normalised;
  out->q = Real(1) / (Real(1) + out->d) + x;
  out->found = h.force_closure && h.epsilon >= params.epsilon_threshold;
  return Status::kOk;
}

}  // namespace slicegrasp
