// plan.cpp — the pipeline, keeping the best K grasps.
#include "slicegrasp/plan.hpp"

#include <algorithm>

namespace slicegrasp {
namespace {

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
  out->num_best = 0;
  out->contacts = PoolSummary{};
  if (params.best_k < 1 || params.best_k > kMaxBest) return Status::kInvalidArgument;
  if (!ok(gripper.validate())) return Status::kInvalidArgument;
  if (params.use_cog_override && !params.cog_override.allFinite()) return Status::kInvalidArgument;

  Status s = analyse_object(points, gripper, params.classifier, &out->object);
  if (!ok(s)) return s;
  s = st.octree.build(points, params.octree);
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

  RankedGrasp cur;
  PoolSummary& sum = out->contacts;
  for (std::size_t i = 0; i < out->pool_size; ++i) {
    cur.candidate = st.pool[i];
    s = find_contacts(st.octree, gripper, cur.candidate, params.slice, &cur.contacts);
    if (!ok(s)) return s;
    ++out->tested;
    sum.add(cur.contacts);
    if (cur.contacts.outcome != Outcome::kBothFingers) continue;

    // Only a grasp that beats the K-th best needs its exact Q; when that one
    // is found, no grasp below its Q can enter, found or not.
    QualityParams qp = params.quality;
    if (!params.exact_quality && out->num_best == params.best_k &&
        out->best[params.best_k - 1].quality.found) {
      qp.rank_above = out->best[params.best_k - 1].quality.q;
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
    if (!ok(s)) return s;
    ++out->evaluated;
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
