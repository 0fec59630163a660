// plan.cpp — the pipeline, keeping the best K grasps.
#include "slicegrasp/plan.hpp"

#include <algorithm>
#include <limits>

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
  // Assigned by halves: the comma initializer trips GCC 12's -Warray-bounds
  // (a false positive inside Eigen's SSE path) when Real is float.
  Wrench out;
  if (to_gripper) {
    out.head<3>() = R.transpose() * f;
    out.tail<3>() = R.transpose() * t;
  } else {
    out.head<3>() = R * f;
    out.tail<3>() = R * t;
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

// The ranking class of a grasp: found 2, other force closure 1, else 0.
int rank_class(const GraspQuality& q) noexcept {
  return q.found ? 2 : (q.force_closure ? 1 : 0);
}

// Upper bound of a grasp's Q (its Q when epsilon is exact), formed as Q is
// (1 / (1 + d) + x), so rounding keeps it at or above the exact Q.
Real q_upper(const GraspQuality& q) noexcept {
  return q.epsilon_exact ? q.q : Real(1) / (Real(1) + q.d) + q.epsilon_upper;
}

// The best K so far and the hints of the last force-closure grasps.
struct Ranking {
  PlanResult& out;
  std::size_t k;
  Wrench hints_g[kUpperHints];  // gripper frame, a ring
  Wrench hints[kUpperHints];    // the current candidate's object frame
  std::size_t num_hints = 0, next_hint = 0;

  bool full_of_found() const noexcept {
    return out.num_best == k && out.best[k - 1].quality.found;
  }
  // Quality parameters for a grasp whose exact Q matters only if it can enter
  // the best K: the shortcut once they are full of found grasps, with hints.
  // `decide_only`: the hull stops once force closure and found are known.
  QualityParams shortcut(const QualityParams& base, const Mat3& R, bool decide_only) noexcept {
    QualityParams qp = base;
    if (decide_only) {
      qp.rank_above = std::numeric_limits<Real>::infinity();
    } else if (full_of_found()) {
      qp.rank_above = out.best[k - 1].quality.q;
    } else {
      return qp;
    }
    for (std::size_t i = 0; i < num_hints; ++i) hints[i] = turn(R, hints_g[i], false);
    qp.hull.upper_hints = hints;
    qp.hull.num_upper_hints = num_hints;
    return qp;
  }
  void add_hint(const Mat3& R, const GraspQuality& q) noexcept {
    if (!q.force_closure) return;
    hints_g[next_hint] = turn(R, q.weakest, true);
    next_hint = (next_hint + 1) % kUpperHints;
    num_hints = std::min(num_hints + 1, kUpperHints);
  }
  // Inserts into the sorted best-K list when it beats the K-th.
  void offer(const RankedGrasp& g) noexcept {
    std::size_t pos = out.num_best;
    if (pos == k) {
      if (!better(g, out.best[pos - 1])) return;
      --pos;
    } else {
      ++out.num_best;
    }
    while (pos > 0 && better(g, out.best[pos - 1])) {
      out.best[pos] = out.best[pos - 1];
      --pos;
    }
    out.best[pos] = g;
  }
};

// Runs evaluate_grasp; a hull that exceeds its pool or breaks down is counted
// and reported as kOk with *usable false; other errors are returned.
Status evaluate(const RankedGrasp& g, const QualityParams& qp, PlannerScratch& st,
                PlanResult* out, GraspQuality* q, bool* usable) noexcept {
  *usable = false;
  const Status s = evaluate_grasp(g.contacts, out->cog, out->rho, qp, st.hull, st.wrenches, q);
  if (s == Status::kCapacityExceeded) {
    ++out->hull_capacity_errors;
    return Status::kOk;
  }
  if (s == Status::kDegenerate) {  // the hull broke down numerically on this grasp
    ++out->hull_failures;
    return Status::kOk;
  }
  *usable = ok(s);
  return s;
}

void count(const GraspQuality& q, int sign, PlanResult* out) noexcept {
  auto add = [sign](std::size_t& c, bool yes) {
    if (yes) c = sign > 0 ? c + 1 : c - 1;
  };
  add(out->evaluated, true);
  add(out->force_closure, q.force_closure);
  add(out->found, q.found);
  add(out->quality_shortcuts, !q.epsilon_exact);
}

}  // namespace

Status plan(const PointSet& points, const GripperModel& gripper, const PlanParams& params,
            PlannerScratch& st, PlanResult* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  out->pool_size = out->tested = out->evaluated = out->force_closure = out->found = 0;
  out->hull_capacity_errors = 0;
  out->hull_failures = 0;
  out->quality_shortcuts = 0;
  out->two_pass = false;
  out->failed_candidate = PlanResult::kNoCandidate;
  out->num_best = 0;
  out->contacts = PoolSummary{};
  if (params.best_k < 1 || params.best_k > kMaxBest) return Status::kInvalidArgument;
  if (!ok(gripper.validate())) return Status::kInvalidArgument;
  if (params.use_cog_override && !params.cog_override.allFinite()) return Status::kInvalidArgument;
  // plan() sets the ranking shortcut itself; a caller's own bound would drop
  // grasps from the best K differently in one pass, two passes and exact mode.
  if (params.quality.rank_above != -std::numeric_limits<Real>::infinity()) return Status::kInvalidArgument;
  // Checked here too: with no candidate on both fingers evaluate_grasp() never
  // ran, so a NaN mu or an unknown metric gave kOk.
  if (!valid_quality(params.quality)) return Status::kInvalidArgument;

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
  if (!std::isfinite(out->rho)) return Status::kInvalidArgument;  // a cog_override far from the points
  // The pool is sampled about the centre of gravity: with an override, the
  // frame's extents and radii are measured about it too.
  ObjectFrame about_cog = out->object;
  if (params.use_cog_override) measure_about(points, out->cog, &about_cog);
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

  Ranking rank{*out, params.best_k, {}, {}, 0, 0};
  PoolSummary& sum = out->contacts;
  const bool two_pass =
      !params.exact_quality && st.cache.size > 0 && out->pool_size <= st.cache.size;
  out->two_pass = two_pass;
  // Pass 2 of the two-pass plan walks this many cached grasps.
  std::size_t cached = 0;
  RankedGrasp single;
  for (std::size_t i = 0; i < out->pool_size; ++i) {
    RankedGrasp& cur = two_pass ? st.cache[cached] : single;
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
    // is found, no grasp below its Q can enter, found or not. Pass 1 of two
    // needs only force closure and found, and bounds of Q for pass 2.
    const QualityParams qp = params.exact_quality
                                 ? params.quality
                                 : rank.shortcut(params.quality, cur.contacts.pose.R, two_pass);
    bool usable = false;
    s = evaluate(cur, qp, st, out, &cur.quality, &usable);
    if (!ok(s)) {
      out->failed_candidate = cur.candidate.index;
      return s;
    }
    if (!usable) continue;
    count(cur.quality, +1, out);
    if (!params.exact_quality) rank.add_hint(cur.contacts.pose.R, cur.quality);
    if (two_pass) {
      st.cache_order[cached] = static_cast<std::uint32_t>(cached);
      ++cached;
    } else {
      rank.offer(cur);
    }
  }
  if (!two_pass) return Status::kOk;

  // Pass 2: by ranking class, then by the middle of the bounds of Q, best
  // first (it predicts the order of the exact Q better than either bound).
  // Once the best K are full, a grasp whose class is lower than the K-th's
  // cannot enter, nor can any after it; one whose upper bound is below the
  // K-th's Q is skipped.
  std::sort(st.cache_order.data, st.cache_order.data + cached,
            [&](std::uint32_t a, std::uint32_t b) {
              const GraspQuality &qa = st.cache[a].quality, &qb = st.cache[b].quality;
              const int ca = rank_class(qa), cb = rank_class(qb);
              if (ca != cb) return ca > cb;
              const Real ma = qa.q + q_upper(qa), mb = qb.q + q_upper(qb);
              if (ma != mb) return ma > mb;
              return st.cache[a].candidate.index < st.cache[b].candidate.index;
            });
  for (std::size_t j = 0; j < cached; ++j) {
    RankedGrasp& cur = st.cache[st.cache_order[j]];
    if (out->num_best == params.best_k) {
      const GraspQuality& kth = out->best[params.best_k - 1].quality;
      const int c = rank_class(cur.quality), ck = rank_class(kth);
      if (c < ck) break;
      if (c == ck && q_upper(cur.quality) < kth.q) continue;
    }
    if (!cur.quality.epsilon_exact) {
      const GraspQuality first = cur.quality;
      bool usable = false;
      s = evaluate(cur, rank.shortcut(params.quality, cur.contacts.pose.R, false), st, out,
                   &cur.quality, &usable);
      if (!ok(s)) {  // the counts keep pass 1's answer for this grasp
        out->failed_candidate = cur.candidate.index;
        return s;
      }
      count(first, -1, out);  // replaced by the answer below, or by a hull error
      if (!usable) continue;
      count(cur.quality, +1, out);
      rank.add_hint(cur.contacts.pose.R, cur.quality);
      if (!cur.quality.epsilon_exact) continue;  // proved unable to enter
    }
    rank.offer(cur);
  }
  return Status::kOk;
}

}  // namespace slicegrasp
