// onboard_plan.cpp — the on-board plan and its report (see onboard_plan.hpp).
#include "onboard_plan.hpp"

#include "sample_points.hpp"

namespace onboard {

using namespace slicegrasp;

PointSet sample_cloud() noexcept {
  PointSet p;
  p.xyz = kSampleXyz;
  p.count = kSampleCount;
  return p;
}

PlanParams plan_params() noexcept {
  PlanParams p;
  p.best_k = kBestK;
  return p;
}

Status run_plan(OnboardStorage& storage, PlanResult* out) noexcept {
  return plan(sample_cloud(), default_gripper(), plan_params(), storage, out);
}

namespace {

TextBuffer& line(TextBuffer& out, const char* k, std::size_t v) noexcept {
  return out.key(k).uinteger(v).text("\n");
}
TextBuffer& line(TextBuffer& out, const char* k, Real v) noexcept {
  return out.key(k).fixed(v, 9).text("\n");
}
TextBuffer& line(TextBuffer& out, const char* k, const char* v) noexcept {
  return out.key(k).text(v).text("\n");
}

}  // namespace

void write_report(Status status, const PlanResult& r, TextBuffer& out) noexcept {
  line(out, "sample", kSampleName);
  line(out, "points", kSampleCount);
  line(out, "status", to_string(status));
  line(out, "class", to_string(r.object.cls));
  line(out, "pool", r.pool_size);
  line(out, "tested", r.tested);
  line(out, "both_fingers", r.contacts.both_fingers);
  line(out, "evaluated", r.evaluated);
  line(out, "force_closure", r.force_closure);
  line(out, "found", r.found);
  line(out, "hull_capacity_errors", r.hull_capacity_errors);
  line(out, "hull_failures", r.hull_failures);
  out.key("ranked");
  for (std::uint32_t i = 0; i < r.num_best; ++i) {
    out.text(i == 0 ? "" : ",").uinteger(r.best[i].candidate.index);
  }
  out.text("\n");
  if (r.num_best == 0) return;
  const RankedGrasp& b = r.best[0];
  line(out, "best_index", std::size_t{b.candidate.index});
  line(out, "best_type", to_string(b.contacts.type));
  line(out, "best_found", b.quality.found ? "yes" : "no");
  line(out, "best_contacts", std::size_t{b.contacts.num_contacts});
  line(out, "best_q", b.quality.q);
  line(out, "best_epsilon", b.quality.epsilon);
  line(out, "best_d", b.quality.d);
  line(out, "best_advance_m", b.contacts.advance);
  line(out, "best_theta_f0_proximal_rad", b.contacts.theta[0][0]);
  line(out, "best_theta_f0_distal_rad", b.contacts.theta[0][1]);
  line(out, "best_theta_f1_proximal_rad", b.contacts.theta[1][0]);
  line(out, "best_theta_f1_distal_rad", b.contacts.theta[1][1]);
}

}  // namespace onboard
