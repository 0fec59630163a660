// slicegrasp/plan.hpp — the whole planner in one call, over static storage.
//
// Why it exists: on a robot or in gripper firmware a user wants one function:
// points in, ranked grasps out, with no heap and a memory bill known at
// compile time. plan() runs Algorithm 1 and section III-C end to end:
//
//   octree (with its node frames) -> analyse_object (class, principal frame,
//   cog, rho) -> pool -> for each candidate: find_contacts -> (both fingers?)
//   evaluate_grasp -> keep the best K: found grasps first, then other
//   force-closure grasps, then the rest; within each, higher Q first, then
//   lower pool index.
//
// Speed without changing an answer: the candidates are evaluated in order of
// the distance from the centre of gravity to their approach line (the
// storage's pool is back in pool order on return), and once the best K are
// full of found grasps a hull stops as soon as it proves its grasp cannot
// enter them. The proof is an upper bound of epsilon; each hull gets the
// weakest directions of the last 8 force-closure grasps, turned into its
// candidate's frame, as HullParams::upper_hints. The counts and the best K
// are the same with PlanParams::exact_quality (tests/test_plan.cpp), as long
// as no hull exceeds its facet pool or breaks down: a hull that would do so
// only if computed exactly is counted as an error in one mode and evaluated
// in the other (such a grasp never enters the best K in any mode).
//
// Two passes, when the storage has a grasp cache (PlannerStorage's fifth
// parameter) that holds the whole pool: pass 1 runs the contact search and a
// hull that stops as soon as force closure and "found" are decided (a few
// support steps), keeping each grasp with its bounds of Q; pass 2 walks the
// grasps by ranking class, then by the middle of their bounds, best first,
// and computes exact Q for every grasp until the best K are full of found
// grasps, and after that only for a grasp whose upper bound still reaches the
// K-th best (others stop as soon as they prove they cannot). Exact hulls are
// the dominant cost of a plan, and pass 2 needs about half as many of them as
// the single pass on objects whose grasps all score alike (a sphere). The
// answer (counts, best K) is the same as with one pass or with exact_quality,
// with the same proviso on hull errors.
//
// The centre of gravity is the centroid of the points and rho the radius of
// their bounding sphere about it (ObjectFrame::centroid, ::rho), unless
// PlanParams::cog_override is set. Only candidates whose fingers both touch
// are evaluated; the rest are "tested" but never found.
//
// Memory: PlannerStorage<P, N, C, F, G> holds the octree (P points, N nodes),
// the pool (C candidates), one hull (F facets), the wrench scratch (the
// contact search needs no workspace) and the grasp cache (G grasps, about
// 1,732 B each in double; G = 0 by default, the single pass, for on-board
// use). Without the cache plan() keeps one candidate's contacts at a time and
// the best K in PlanResult. Re-entrant: one storage per thread.
#pragma once

#include "slicegrasp/octree.hpp"
#include "slicegrasp/pca.hpp"
#include "slicegrasp/pool.hpp"
#include "slicegrasp/quality.hpp"
#include "slicegrasp/slicing.hpp"

namespace slicegrasp {

#ifndef SLICEGRASP_MAX_BEST
#define SLICEGRASP_MAX_BEST 16
#endif
/// Largest K of the best-K list in PlanResult.
constexpr std::size_t kMaxBest = SLICEGRASP_MAX_BEST;

struct PlanParams {
  OctreeParams octree;
  ClassifierParams classifier;
  PoolParams pool;
  SliceParams slice;
  /// quality.rank_above must stay at its default (-infinity): plan() sets the
  /// ranking shortcut itself (kInvalidArgument otherwise).
  QualityParams quality;
  std::uint32_t best_k = 5;   ///< 1..kMaxBest
  /// Compute every evaluated grasp's epsilon exactly, in one pass. Off
  /// (default): once the best-K list is full of found grasps, a grasp's hull
  /// stops as soon as it proves the grasp cannot enter the list
  /// (QualityParams::rank_above); with a grasp cache, pass 1 stops every hull
  /// once force closure and found are decided. The counts and the best K are
  /// the same either way (see above for hull errors).
  bool exact_quality = false;
  bool use_cog_override = false;
  Vec3 cog_override = Vec3::Zero();  ///< object frame, m, when use_cog_override
};

struct RankedGrasp {
  GraspCandidate candidate;
  GraspContacts contacts;
  GraspQuality quality;
};

struct PlanResult {
  ObjectFrame object;
  Vec3 cog = Vec3::Zero();
  Real rho = Real(0);
  std::size_t pool_size = 0;
  std::size_t tested = 0;        ///< candidates run through the contact search
  std::size_t evaluated = 0;     ///< candidates with both fingers, quality computed
  std::size_t force_closure = 0;
  std::size_t found = 0;         ///< force closure and epsilon >= threshold
  std::size_t hull_capacity_errors = 0;  ///< grasps whose hull exceeded the facet pool
  std::size_t hull_failures = 0;  ///< grasps whose hull broke down numerically (kDegenerate)
  std::size_t quality_shortcuts = 0;  ///< grasps whose final epsilon is a bound (see exact_quality)
  bool two_pass = false;         ///< the grasp cache held the pool: plan() ran two passes
  /// When a candidate's contact search or quality returned the error: its
  /// pool index (GraspCandidate::index; candidates are not evaluated in pool
  /// order). kNoCandidate otherwise.
  std::size_t failed_candidate = kNoCandidate;
  static constexpr std::size_t kNoCandidate = static_cast<std::size_t>(-1);
  PoolSummary contacts;
  std::uint32_t num_best = 0;
  RankedGrasp best[kMaxBest];    ///< best first
};

/// Storage of a plan; erased base below.
class PlannerScratch {
 public:
  PlannerScratch(const PlannerScratch&) = delete;
  PlannerScratch& operator=(const PlannerScratch&) = delete;

  OctreeBase& octree;
  Span<GraspCandidate> pool;
  HullBase& hull;
  Span<Wrench> wrenches;
  /// The two-pass grasp cache (empty: single pass) and its sort keys, one per
  /// cached grasp (PlannerStorage makes both spans the same size).
  Span<RankedGrasp> cache;
  Span<std::uint32_t> cache_order;

 protected:
  PlannerScratch(OctreeBase& o, Span<GraspCandidate> p, HullBase& h, Span<Wrench> w,
                 Span<RankedGrasp> c, Span<std::uint32_t> co) noexcept
      : octree(o), pool(p), hull(h), wrenches(w), cache(c), cache_order(co) {}
  ~PlannerScratch() = default;
};

namespace detail {
template <std::size_t P, std::size_t N, std::size_t C, std::size_t F, std::size_t G>
struct PlannerArrays {
  Octree<P, N> octree_storage;
  std::array<GraspCandidate, C> pool_storage;
  Hull6<kMaxWrenchesPerGrasp, F> hull_storage;
  std::array<Wrench, kMaxWrenchesPerGrasp> wrench_storage;
  std::array<RankedGrasp, G> cache_storage;
  std::array<std::uint32_t, G> order_storage;
};
}  // namespace detail

/// All the memory plan() needs. Put it in static storage. MaxCachedGrasps > 0
/// enables the two-pass plan for pools of up to that many candidates (larger
/// pools run the single pass; the answer is the same).
template <std::size_t MaxPoints, std::size_t MaxNodes, std::size_t MaxCandidates,
          std::size_t MaxFacets, std::size_t MaxCachedGrasps = 0>
class PlannerStorage final
    : private detail::PlannerArrays<MaxPoints, MaxNodes, MaxCandidates, MaxFacets, MaxCachedGrasps>,
      public PlannerScratch {
  using A = detail::PlannerArrays<MaxPoints, MaxNodes, MaxCandidates, MaxFacets, MaxCachedGrasps>;

 public:
  static constexpr std::size_t kBytes = sizeof(A);
  PlannerStorage() noexcept
      : PlannerScratch(A::octree_storage,
                       Span<GraspCandidate>(A::pool_storage.data(), MaxCandidates),
                       A::hull_storage,
                       Span<Wrench>(A::wrench_storage.data(), kMaxWrenchesPerGrasp),
                       Span<RankedGrasp>(A::cache_storage.data(), MaxCachedGrasps),
                       Span<std::uint32_t>(A::order_storage.data(), MaxCachedGrasps)) {}
};

/// Plans grasps on `points` for `gripper`. Errors: those of the stages
/// (kInvalidArgument, kEmptyInput, kDegenerate, kCapacityExceeded for the
/// octree or the pool; analyse_object() checks the points and their normals
/// first), kInvalidArgument for a cog_override so far away that rho is not
/// finite and for quality params that valid_quality() refuses (checked before
/// any work, found grasps or not); out->... holds what was computed up to the
/// error.
/// A hull that exceeds its facet pool is counted in hull_capacity_errors, one
/// that breaks down numerically in hull_failures; either grasp is skipped
/// (never ranked), the plan goes on.
Status plan(const PointSet& points, const GripperModel& gripper, const PlanParams& params,
            PlannerScratch& storage, PlanResult* out) noexcept;

}  // namespace slicegrasp
