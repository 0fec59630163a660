// slicegrasp/quality.hpp — the compact grasp quality of section III-C, eq. (4).
//
// Why it exists: it ranks the grasps of the pool. It combines a wrench-space
// measure x (epsilon or the normalised volume of the grasp wrench space) with
// a term that prefers grasps near the centre of gravity:
//
//     Q = 1 / (1 + d) + x
//
//  * Wrenches: contact_wrenches() of every contact (wrench.hpp conventions),
//    torques about the centre of gravity `cog`, divided by rho.
//  * Hull: Hull6 gives force closure, epsilon and the volume v. With the
//    epsilon metric only HullBase::epsilon() runs (same epsilon, no volume);
//    with the volume metric the whole hull is built.
//  * x = epsilon (Ferrari-Canny, 0 when not force closure), or
//    x = v / V_ref with V_ref = pi^3 / 6 * (sqrt 2)^6 = 4 pi^3 / 3 (about
//    41.34), the volume of the 6-ball of radius sqrt 2 that holds every
//    wrench (|f| = 1, |tau| <= 1), so 0 <= x <= 1; x = 0 when not force closure.
//  * d = |c - cog| / rho with c the grasp centre, defined as the centroid of the
//    contact positions (the origin of the grasp's wrench frame).
//  * A grasp is "found" when it is force closure and epsilon >= the documented
//    epsilon_threshold (default 0.01).
#pragma once

#include <limits>

#include "slicegrasp/hull6.hpp"
#include "slicegrasp/slicing.hpp"

namespace slicegrasp {

enum class QualityMetric : std::uint8_t { kEpsilon = 0, kVolume = 1 };
const char* to_string(QualityMetric m) noexcept;

/// V_ref of the volume normalisation (see above).
constexpr Real kWrenchVolumeRef = Real(41.341702240399755);

struct QualityParams {
  FrictionParams friction;
  HullParams hull;
  QualityMetric metric = QualityMetric::kEpsilon;
  Real epsilon_threshold = Real(0.01);
  /// Ranking shortcut (epsilon metric only): the caller needs the exact Q only
  /// if it exceeds rank_above. Above that, or at -infinity (default), epsilon
  /// is exact; below it the hull may stop early (GraspQuality::epsilon_exact
  /// false), with force_closure and found still exact. Overrides
  /// hull.stop_below and hull.decide_at (set to epsilon_threshold).
  Real rank_above = -std::numeric_limits<Real>::infinity();
};

struct GraspQuality {
  int rank = 0;                  ///< affine dimension of the wrench set
  bool force_closure = false;
  bool found = false;            ///< force closure and epsilon >= threshold
  Real epsilon = Real(0);
  Real volume = Real(0);         ///< raw 6-D volume (computed only for the volume metric)
  bool volume_valid = false;     ///< whether `volume` was computed
  Real volume_normalised = Real(0);  ///< v / kWrenchVolumeRef
  Real d = Real(0);              ///< |grasp centre - cog| / rho
  Real q = Real(0);              ///< eq. (4)
  Vec3 grasp_centre = Vec3::Zero();
  std::uint32_t wrenches = 0;
  Real hull_joggle = Real(0);    ///< HullResult::joggle: 0, or the move that recovered the hull
  /// False when the ranking shortcut stopped the hull early: epsilon (and q)
  /// are then lower bounds, epsilon_upper an upper bound, and q < rank_above.
  bool epsilon_exact = true;
  Real epsilon_upper = Real(0);
  /// Force closure only (else zero): the unit wrench direction (object frame,
  /// torque about cog over rho) the grasp resists least. The nearest facet's
  /// normal when epsilon_exact; after an early stop the direction that proved
  /// epsilon_upper. plan() turns these into QualityParams::hull.upper_hints.
  Wrench weakest = Wrench::Zero();
};

/// Maximum number of wrenches of one grasp: every contact with the most cone
/// edges and the two soft-finger edges.
constexpr std::size_t kMaxWrenchesPerGrasp = kMaxContactsPerGrasp * (kMaxConeEdges + 2);

/// True when evaluate_grasp() accepts `p`, whatever the grasp:
/// valid_friction(p.friction), epsilon_threshold finite and >= 0, rank_above
/// not NaN, and a metric that is a QualityMetric value (p.hull is checked by
/// the hull when it runs).
bool valid_quality(const QualityParams& p) noexcept;

/// Quality of `grasp` (its contacts; nothing else is read). `scratch` holds the
/// wrenches (>= contacts * wrenches_per_contact). Errors: kInvalidArgument
/// (params that valid_quality() refuses, also for a grasp with no contact;
/// rho <= 0 or not finite, cog not finite, num_contacts >
/// kMaxContactsPerGrasp; a contact whose wrenches are not finite, see
/// contact_wrenches(): then d is finite too, for contacts anywhere in the
/// type's range), kCapacityExceeded (scratch or the hull's pools too
/// small: the answer is undefined). A grasp with no contact is a defined answer
/// (rank 0, Q = 1/(1+d) with d = |cog - cog| = 0 -> not found).
Status evaluate_grasp(const GraspContacts& grasp, const Vec3& cog, Real rho,
                      const QualityParams& params, HullBase& hull, Span<Wrench> scratch,
                      GraspQuality* out) noexcept;

}  // namespace slicegrasp
