// slicegrasp/hull6.hpp — an exact, allocation-free 6-D convex hull (quickhull).
//
// Why it exists: the grasp wrench space is the convex hull of the contact
// wrenches (paper eq. 3); force closure, epsilon (Ferrari-Canny) and the hull
// volume v all come from it. qhull allocates, is not re-entrant without care,
// and costs milliseconds per grasp; this one works in pools fixed at compile
// time and keeps no global state.
//
// Algorithm: quickhull (Barber, Dobkin, Huhdanpaa 1996) with simplicial facets.
// An initial 6-simplex is grown greedily (each new vertex the point farthest
// from the affine span of the previous ones); every other point joins the
// outside set of a facet it lies above; then, while an outside set is
// non-empty, its farthest point is added: the facets it sees are removed and
// the horizon ridges are coned to it. The coned facets are linked to each
// other by walking around each 4-face of the horizon through the visible
// facets (exact; no ridge table). compute() finds every facet's
// hyperplane afresh from its own vertices by re-orthogonalised Gram-Schmidt
// (robust for thin facets); epsilon() takes it from the pencil of the visible
// and the horizon facet's planes (O(d), 2.5x faster overall), falling back to
// Gram-Schmidt when the vertices do not lie on it to 0.01 tol. Pencil planes
// can accumulate error over generations (in compute() they once lost 4e-4 of
// a flat-patch hull's volume), which is why epsilon() checks its finished
// hull (below) and compute() does not use them. Facets are oriented by an
// interior point (the initial simplex's centroid), never by vertex order.
//
// Tolerance: a point counts as above a facet when its distance exceeds
// tol = distance_tolerance * S, S = the largest absolute coordinate of the
// input; points within tol of the hull are treated as inside. The answers are
// exact up to that tolerance (default 1e-12 relative in double; float builds
// use the HullNumerics constants below).
//
// Answers, for n points w_i in R^6 (n <= MaxPoints <= 65535):
//  * rank: the dimension of their affine hull (0..6). rank < 6 is a defined,
//    lower-dimensional answer: no force closure, epsilon = 0, volume = 0.
//  * force_closure: the origin is strictly inside: min over facets of the
//    origin's distance exceeds closure_tolerance (default 1e-9, absolute, in
//    wrench units).
//  * epsilon: that minimum distance (Ferrari-Canny) when force_closure, else 0.
//  * volume: the 6-D volume, as the sum of the simplices (facet, interior point),
//    each signed by an orientation carried across the ridges: near-coplanar
//    input (flat contact patches) can leave a few facets folded over their
//    neighbours, every point still inside every facet, which an unsigned sum
//    counted twice (0.8 % above qhull on one such set).
//  * weakest: the unit outward normal of the nearest facet (the wrench
//    direction the grasp resists least), when force_closure.
// Errors: kInvalidArgument (a non-finite coordinate, or tolerances <= 0),
// kCapacityExceeded (more points than MaxPoints, or the facet pool ran out),
// kDegenerate (rounding made the hull inconsistent: a new facet without a
// hyperplane, a horizon that is not a manifold, or a finished hull that some
// input point (compute) or hull vertex (epsilon) lies outside of by more than
// 1000 tol; every answer is checked so. It stayed so after three
// retries on copies moved by up to 1e-9, 1e-7 and 1e-5 of S: qhull's joggle
// idea; a recovered answer is exact to about that move, which it reports in
// HullResult::joggle; coplanar contact patches need it, random input rarely). After an error
// the answer is undefined and must not be used; the pools stay valid.
// Range: the volume grows as S^6 and the distances are found through squared
// norms, so S should stay within about 1e-50..1e50 in double (1e-6..1e6 in
// float) for S^6 to be representable; far outside it (S = 1e155 or 1e-160)
// rounding can leave a kDegenerate hull or a volume of 0 or inf. The input is
// not rescaled: the planner's wrenches (unit contact forces, torques over rho)
// have S of about 1; scale other input to about 1 before calling.
// Cost: O(n f) with f hull facets; memory: see Hull6::kBytes.
#pragma once

#include <array>
#include <limits>

#include "slicegrasp/wrench.hpp"

namespace slicegrasp {

/// The hull's numerical constants for the build's Real. Double: the values
/// the header comment gives. Float (SLICEGRASP_REAL_FLOAT, single-precision
/// FPUs): float resolves about 1.2e-7 relative, so the distance tolerance is
/// 2e-6 relative (about 16 ulps), force closure needs 1e-6, a pencil plane is
/// accepted to half the tolerance, and the joggles are 1e-6, 1e-5, 1e-4.
struct HullNumerics {
  static constexpr bool kFloat = sizeof(Real) < sizeof(double);
  static constexpr Real kDistanceTolerance = kFloat ? Real(2e-6) : Real(1e-12);
  static constexpr Real kClosureTolerance = kFloat ? Real(1e-6) : Real(1e-9);
  static constexpr Real kPencilAccept = kFloat ? Real(0.5) : Real(0.01);  ///< of tol
  static constexpr Real kJoggleFirst = kFloat ? Real(1e-6) : Real(1e-9);  ///< of S
  static constexpr Real kJoggleStep = kFloat ? Real(10) : Real(100);
};

struct HullParams {
  /// Relative to the largest |coordinate|; default 1e-12 (double), 2e-6 (float).
  Real distance_tolerance = HullNumerics::kDistanceTolerance;
  /// Absolute, wrench units; default 1e-9 (double), 1e-6 (float).
  Real closure_tolerance = HullNumerics::kClosureTolerance;
  /// epsilon() only, for ranking: it may stop before converging once it has
  /// proved epsilon < stop_below, provided it has also decided force closure
  /// and on which side of `decide_at` epsilon lies. It then reports a lower
  /// bound as epsilon (epsilon_exact = false). -infinity (default): never.
  Real stop_below = -std::numeric_limits<Real>::infinity();
  Real decide_at = Real(0);  ///< wrench units; see stop_below
  /// epsilon() only: directions whose support values bound epsilon from
  /// above before the first iteration (epsilon <= max_i u.w_i for every unit
  /// u), so that stop_below can end the hull as soon as force closure and the
  /// decide_at side are known. Any length > 0 (normalised inside; zero or
  /// non-finite ones are ignored). They change only how early the hull may
  /// stop, never an exact answer; good ones are the weakest directions of
  /// similar grasps (see plan.hpp). nullptr / 0: none.
  const Wrench* upper_hints = nullptr;
  std::size_t num_upper_hints = 0;
};

struct HullResult {
  int rank = 0;
  bool force_closure = false;
  Real epsilon = Real(0);
  Real volume = Real(0);
  bool volume_valid = false;   ///< false from epsilon(), which skips the volume
  Wrench weakest = Wrench::Zero();
  std::uint32_t facets = 0;    ///< live facets of the final hull
  std::uint32_t vertices = 0;  ///< input points that are hull vertices
  Real joggle = Real(0);       ///< 0, or how far (absolute) the input was moved to recover
  /// False when epsilon() stopped early (HullParams::stop_below): epsilon is
  /// then a lower bound and epsilon_upper an upper bound of the true value;
  /// force_closure and the decide_at comparison are still exact.
  bool epsilon_exact = true;
  Real epsilon_upper = std::numeric_limits<Real>::infinity();
  /// With force closure: weakest, or after an early stop of epsilon() the
  /// unit direction whose support value is epsilon_upper.
  Wrench upper_direction = Wrench::Zero();
};

/// One simplicial facet: outward unit normal n, offset b (n.x <= b inside).
struct HullFacet {
  Real n[6];
  Real b;
  std::uint32_t neighbor[6];  ///< neighbor[k] shares every vertex but vertex[k]
  std::uint16_t vertex[6];
  std::int32_t outside;       ///< head of this facet's outside list, -1 if none
  std::uint32_t mark;         ///< visit stamp of the current iteration (during an insertion, a coned facet's parent)
  bool alive;
  bool queued;                ///< on the pending stack
};

class HullBase {
 public:
  HullBase(const HullBase&) = delete;
  HullBase& operator=(const HullBase&) = delete;

  /// Computes the hull of `points` (see the header comment).
  Status compute(Span<const Wrench> points, const HullParams& params, HullResult* out) noexcept;

  /// Force closure and epsilon only, without the whole hull: an inner hull is
  /// grown by support points in the direction of its facet nearest the origin
  /// (Zheng, "An efficient algorithm for a grasp quality measure", T-RO 2013)
  /// until no point lies beyond that facet; its offset is then epsilon. Same
  /// answers as compute() (rank, force_closure, epsilon, weakest); volume is
  /// not computed (volume_valid = false) and facets/vertices describe the
  /// inner hull. Usually far fewer facets than compute().
  Status epsilon(Span<const Wrench> points, const HullParams& params, HullResult* out) noexcept;

  /// Live facets after compute() (for tests and diagnostics).
  std::size_t facet_capacity() const noexcept { return max_facets_; }
  std::size_t facet_slots_used() const noexcept { return used_; }
  const HullFacet& facet(std::size_t i) const noexcept { return facets_[i]; }

 protected:
  HullBase(HullFacet* facets, std::size_t max_facets, std::uint32_t* list_a,
           std::uint32_t* list_b, std::uint32_t* list_c, std::int32_t* next, Wrench* jog, Real* work,
           std::size_t max_points) noexcept
      : facets_(facets), max_facets_(max_facets), visible_(list_a),
        created_(list_b), pending_(list_c), next_(next), jog_(jog), work_(work),
        max_points_(max_points) {}
  ~HullBase() = default;

 private:
  bool alloc_facet(std::uint32_t* id) noexcept;
  Status with_joggle(Span<const Wrench> points, const HullParams& params, HullResult* out,
                     bool full) noexcept;
  Status compute_once(Span<const Wrench> points, const HullParams& params, HullResult* out) noexcept;
  Status epsilon_once(Span<const Wrench> points, const HullParams& params, HullResult* out) noexcept;
  Status start(Span<const Wrench> points, const HullParams& params, HullResult* out) noexcept;
  Status insert(std::uint32_t eye, std::uint32_t f, bool redistribute, std::size_t* created) noexcept;
  void finish(const HullParams& params, bool with_volume, HullResult* out) noexcept;
  bool verify(bool vertices_only) noexcept;  // overwrites next_
  bool plane(std::uint32_t f) noexcept;
  bool pencil_plane(std::uint32_t f, std::uint32_t vis, std::uint32_t hor,
                    std::uint32_t eye) noexcept;
  void assign(std::uint32_t point, const std::uint32_t* cand, std::size_t ncand) noexcept;
  Real dist(std::uint32_t f, std::uint32_t point) const noexcept;

  HullFacet* facets_;
  std::size_t max_facets_;
  std::uint32_t* visible_;   // max_facets
  std::uint32_t* created_;   // max_facets
  std::uint32_t* pending_;   // max_facets: facets whose outside set is not empty
  std::int32_t* next_;       // outside-list links, max_points
  Wrench* jog_;              // joggled copy of the input, max_points
  Real* work_;               // 6 * max_points: start()'s residuals, verify()'s vertex columns
  std::size_t max_points_;

  const Wrench* pts_ = nullptr;
  std::size_t n_ = 0;
  std::size_t used_ = 0;
  std::int32_t free_ = -1;   // free list of dead facets, linked through `outside`
  std::uint32_t stamp_ = 0;
  Real tol_ = 0;
  Wrench interior_ = Wrench::Zero();
  std::uint32_t simplex_[7] = {0, 0, 0, 0, 0, 0, 0};
  bool fast_planes_ = false;  // epsilon(): planes from the parent facets' pencil
};

namespace detail {

/// The volume bounded by the live facets among facets[0, used) (live of
/// them), each facet's simplex with `interior` (an interior point; pts are the
/// facets' vertices) signed by an orientation carried from facet to facet
/// across their ridges, breadth first. compute() reports it as the volume:
/// near-coplanar input can leave a few facets folded over their neighbours
/// (every point still inside every facet, so force closure and epsilon
/// stand), and summing |det| counts the folded parts twice (0.8 % above qhull
/// on one flat patch's 80 wrenches); with carried signs a fold and what it
/// covers cancel. Every ridge is checked, crossed or not. Returns true when
/// the live facets form one connected, consistently orientable closed surface
/// whose neighbours are live; otherwise false, with *volume the sum of the
/// unsigned simplices. sign and queue are scratch of `used` entries each.
/// O(facets). Units: those of the points to the sixth power.
bool signed_volume(const HullFacet* facets, std::size_t used, std::uint32_t live, const Wrench* pts,
                   const Wrench& interior, std::uint32_t* sign, std::uint32_t* queue,
                   Real* volume) noexcept;

template <std::size_t MaxPoints, std::size_t MaxFacets>
struct HullStorage {
  std::array<HullFacet, MaxFacets> facets;
  std::array<std::uint32_t, MaxFacets> visible;
  std::array<std::uint32_t, MaxFacets> created;
  std::array<std::uint32_t, MaxFacets> pending;
  std::array<std::int32_t, MaxPoints> next;
  std::array<Wrench, MaxPoints> jog;
  std::array<Real, 6 * MaxPoints> work;
};
}  // namespace detail

/// A hull with its pools. 64 contacts-worth of wrenches (8 contacts x 8 edges)
/// typically need a few thousand facets; Hull6<160, 32768> covers the planner's
/// worst case of 20 contacts x 8 edges on the host.
template <std::size_t MaxPoints, std::size_t MaxFacets>
class Hull6 final : private detail::HullStorage<MaxPoints, MaxFacets>, public HullBase {
  static_assert(MaxPoints >= 7 && MaxPoints <= 65535, "MaxPoints: 7..65535");
  static_assert(MaxFacets >= 7 && MaxFacets <= 0x7FFFFFFF, "MaxFacets: 7..2^31-1");
  using Storage = detail::HullStorage<MaxPoints, MaxFacets>;

 public:
  static constexpr std::size_t kBytes = sizeof(Storage);
  Hull6() noexcept
      : HullBase(Storage::facets.data(), MaxFacets, Storage::visible.data(), Storage::created.data(), Storage::pending.data(),
                 Storage::next.data(), Storage::jog.data(), Storage::work.data(), MaxPoints) {}
};

}  // namespace slicegrasp
