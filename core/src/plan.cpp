// plan.cpp — the pipeline, keeping the best K grasps.
#include "slicegrasp/plan.hpp"

#include <algorithm>

namespace slicegrasp {
namespace {

// Hints for the hull's upper bound: the weakest directions of the last
// force-closure grasps, kept in the gripper frame. Wrenches are about the
// centre of gravity, so turning a grasp about it turns its wrench set by
// diag(R, R): a direction that was weak for one candidate is likely weak for
// its neighbours in the pool, once expressed in their own frame.
constexpr std::size_t kUpperHints = 8;

// (R^T f, R^T tau) when `to_gripper`, else (R f, R tau).
Wrench turn(const Mat3& R, const Wrench& w, bool to_gripper) noexcept {
  const Vec3 f = w.head<3>(), t = w.tail<3>();
  Wrench out;
  if (to_gripper) {
    out << R.transpose() * f, R.transpose() * t;
  } else {
    out << R * f, R * t;
  }
  return out;
}

// Distance from the centre of gravity to the candidate's approach line: the
// grasp centre lies near that line, so this predicts d.
Real approach_offset(const GraspCandidate& c, const Vec3& cog) noexcept {
  const Vec3 a = c.start.R.col(2);
  const Vec3 v = cog - c.start.t;
  return (v - v.dot(a) * a).norm();
}

// Puts st.pool back in pool order (by index) when plan() returns.
struct PoolOrder {
  Span<GraspCandidate> pool;
  std::size_t n;
  ~PoolOrder() {
    std::sort(pool.data, pool.data + n,
              [](const GraspCandidate& a, const GraspCandidate& b) { return a.index < b.index; });
  }
};

bool better(const RankedGrasp& a, const RankedGrasp& b) noexcept {
  if (a.quality.found != b.quality.found) return a.quality.found;
  if (a.quality.force_closure != b.quality.force_closure) return a.quality.force_closure;
  if (a.quality.q != b.quality.q) return a.quality.q > b.quality.q;
  return a.candidate.index < b.candidate.index;  // deterministic ties
}

}  // namespace

Status plan(const PointSet& points, const GripperModel& gripper, const PlanParams& params,
            PlannerScratch& st, PlanResult* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  out->pool_size = out->tested = out->evaluated = out->force_closure = out->found = 0;
  out->hull_capacity_errors = 0;
  out->hull_failures = 0;
  out->quality_shortcuts = 0;
  out->failed_candidate = PlanResult::kNoCandidate;
  out->num_best = 0;
  out->contacts = PoolSummary{};
  if (params.best_k < 1 || params.best_k > kMaxBest) return Status::kInvalidArgument;
  if (!ok(gripper.validate())) return Status::kInvalidArgument;
  if (params.use_cog_override && !params.cog_override.allFinite()) return Status::kInvalidArgument;

  Status s = analyse_object(points, gripper, params.classifier, &out->object);
  if (!ok(s)) return s;
  s = st.octree.build(points, params.octree);
  if (!ok(s)) return s;
  s = st.octree.compute_frames();  // tighter bounds for the contact search
  if (!ok(s)) return s;
  out->cog = params.use_cog_override ? params.cog_override : out->object.centroid;
  out->rho = Real(0);
  for (std::size_t i = 0; i < points.count; ++i) {
    out->rho = std::max(out->rho, (points.point(i) - out->cog).norm());
  }
  if (!(out->rho > Real(0))) return Status::kDegenerate;
  ObjectFrame about_cog = out->object;
  about_cog.centroid = out->cog;
  s = generate_pool(about_cog, gripper, params.pool, st.pool, &out->pool_size);
  if (!ok(s)) return s;
  // Evaluate the candidates nearest the centre of gravity first: the best K
  // then fill early with high-Q grasps, and more of the later hulls can stop
  // as soon as they are proved unable to enter (ranking ties go by pool index,
  // so the order changes no answer). The pool is back in pool order on return.
  const PoolOrder restore{st.pool, out->pool_size};
  std::sort(st.pool.data, st.pool.data + out->pool_size,
            [&](const GraspCandidate& a, const GraspCandidate& b) {
              const Real da = approach_offset(a, out->cog), db = approach_offset(b, out->cog);
              return da != db ? da < db : a.index < b.index;
            });

  RankedGrasp cur;
  PoolSummary& sum = out->contacts;
  Wrench hints_g[kUpperHints];  // gripper frame, a ring
  Wrench hints[kUpperHints];    // this candidate's object frame
  std::size_t num_hints = 0, next_hint = 0;
  for (std::size_t i = 0; i < out->pool_size; ++i) {
    cur.candidate = st.pool[i];
    s = find_contacts(st.octree, gripper, cur.candidate, params.slice, &cur.contacts);
    if (!ok(s)) {
      out->failed_candidate = cur.candidate.index;
      return s;
    }
    ++out->tested;
    sum.add(cur.contacts);
    if (cur.contacts.outcome != Outcome::kBothFingers) continue;

    // Only a grasp that beats the K-th best needs its exact Q; when that one
    // is found, no grasp below its Q can enter, found or not.
    QualityParams qp = params.quality;
    if (!params.exact_quality && out->num_best == params.best_k &&
        out->best[params.best_k - 1].quality.found) {
      qp.rank_above = out->best[params.best_k - 1].quality.q;
      const Mat3& R = cur.contacts.pose.R;
      for (std::size_t k = 0; k < num_hints; ++k) hints[k] = turn(R, hints_g[k], false);
      qp.hull.upper_hints = hints;
      qp.hull.num_upper_hints = num_hints;
    }
    s = evaluate_grasp(cur.contacts, out->cog, out->rho, qp, st.hull, st.wrenches, &cur.quality);
    if (s == Status::kCapacityExceeded) {
      ++out->hull_capacity_errors;
      continue;
    }
    if (s == Status::kDegenerate) {  // the hull broke down numerically on this grasp
      ++out->hull_failures;
      continue;
    }
    if (!ok(s)) {
      out->failed_candidate = cur.candidate.index;
      return s;
    }
    ++out->evaluated;
    if (cur.quality.force_closure && !params.exact_quality) {
      hints_g[next_hint] = turn(cur.contacts.pose.R, cur.quality.weakest, true);
      next_hint = (next_hint + 1) % kUpperHints;
      num_hints = std::min(num_hints + 1, kUpperHints);
    }
    out->force_closure += cur.quality.force_closure ? 1u : 0u;
    out->found += cur.quality.found ? 1u : 0u;
    out->quality_shortcuts += cur.quality.epsilon_exact ? 0u : 1u;

    // Insert into the sorted best-K list.
    std::size_t pos = out->num_best;
    if (pos == params.best_k) {
      if (!better(cur, out->best[pos - 1])) continue;
      --pos;
    } else {
      ++out->num_best;
    }
    while (pos > 0 && better(cur, out->best[pos - 1])) {
      out->best[pos] = out->best[pos - 1];
      --pos;
    }
    out->best[pos] = cur;
  }
  return Status::kOk;
}

}  // namespace slicegrasp
