// main_mps2.cpp — the on-board planning image: plan() on the compiled-in sample,
// on the target, and the report through semihosting.
//
// Prints the report of onboard_plan.cpp, then what only the target knows:
// the plan's cost in SysTick ticks and, calibrated on a loop of known length,
// in executed instructions (exact under QEMU's -icount), and the stack's
// high-water mark. Exit status 0 when plan() returned kOk.
//
// Then, to show where the instructions go, it times stages of the pipeline
// again through their public functions: the octree build, the PCA, the pool,
// and evaluate_grasp() (the hull) on the ranked grasps' contacts. The rest of
// the plan is the contact search.
#include "board.hpp"
#include "onboard_plan.hpp"

namespace {

onboard::OnboardStorage g_storage;
slicegrasp::PlanResult g_result;
char g_text[2048];

// Loop iterations of the tick calibration: 2 instructions each.
constexpr std::uint32_t kCalibrationIterations = 1000000;

struct Clock {
  std::uint64_t cal_ticks;
  std::uint64_t instructions(std::uint64_t ticks) const noexcept {
    const std::uint64_t cal_insns = 2ull * kCalibrationIterations;
    return cal_ticks == 0 ? 0 : (ticks * cal_insns + cal_ticks / 2) / cal_ticks;
  }
};

// Stage costs, in instructions, appended as stage_* lines.
void profile_stages(const Clock& clock, onboard::TextBuffer& out) noexcept {
  using namespace slicegrasp;
  const PointSet pts = onboard::sample_cloud();
  const PlanParams prm = onboard::plan_params();
  std::uint64_t t = mps2::ticks();
  const Status sb = g_storage.octree.build(pts, prm.octree);
  out.key("stage_octree_build_instructions").uinteger(clock.instructions(mps2::ticks() - t)).text("\n");
  ObjectFrame frame;
  t = mps2::ticks();
  const Status sa = analyse_object(pts, default_gripper(), prm.classifier, &frame);
  out.key("stage_pca_instructions").uinteger(clock.instructions(mps2::ticks() - t)).text("\n");
  std::size_t n = 0;
  frame.centroid = g_result.cog;
  t = mps2::ticks();
  const Status sp = generate_pool(frame, default_gripper(), prm.pool, g_storage.pool, &n);
  out.key("stage_pool_instructions").uinteger(clock.instructions(mps2::ticks() - t)).text("\n");
  std::uint64_t hull_ticks = 0;
  std::uint32_t hulls = 0;
  for (std::uint32_t i = 0; i < g_result.num_best; ++i) {
    GraspQuality q;
    t = mps2::ticks();
    const Status sq = evaluate_grasp(g_result.best[i].contacts, g_result.cog, g_result.rho, prm.quality,
                                     g_storage.hull, g_storage.wrenches, &q);
    hull_ticks += mps2::ticks() - t;
    hulls += ok(sq) ? 1u : 0u;
  }
  out.key("stage_quality_per_ranked_grasp_instructions")
      .uinteger(hulls == 0 ? 0 : clock.instructions(hull_ticks) / hulls).text("\n");
  if (!ok(sb) || !ok(sa) || !ok(sp)) out.text("stage_profile=failed\n");
}

}  // namespace

int mps2::image_main() {
  mps2::ticks_start();
  const std::uint64_t cal_ticks = mps2::calibrate_ticks(kCalibrationIterations);
  const std::uint64_t t0 = mps2::ticks();
  const slicegrasp::Status s = onboard::run_plan(g_storage, &g_result);
  const std::uint64_t plan_ticks = mps2::ticks() - t0;

  onboard::TextBuffer out(g_text, sizeof g_text);
  out.text("slicegrasp on-board plan\n");
  onboard::write_report(s, g_result, out);
  const Clock clock{cal_ticks};
  out.key("tick_hz").uinteger(mps2::tick_hz()).text("\n");
  out.key("calibration_instructions").uinteger(2ull * kCalibrationIterations).text("\n");
  out.key("calibration_ticks").uinteger(cal_ticks).text("\n");
  out.key("plan_ticks").uinteger(plan_ticks).text("\n");
  // instructions = ticks * (instructions per tick), rounded.
  out.key("plan_instructions").uinteger(clock.instructions(plan_ticks)).text("\n");
  out.key("storage_bytes").uinteger(sizeof g_storage).text("\n");
  out.key("result_bytes").uinteger(sizeof g_result).text("\n");
  profile_stages(clock, out);
  out.key("stack_used_bytes").uinteger(mps2::stack_high_water()).text("\n");
  out.key("stack_reserved_bytes").uinteger(mps2::stack_size()).text("\n");
  if (out.truncated()) out.text("\nreport truncated\n");
  mps2::console_write(out.c_str());
  return slicegrasp::ok(s) && !out.truncated() ? 0 : 1;
}
