// firmware/onboard_plan/onboard_plan.hpp — the plan the on-board image runs, shared with its host reference.
//
// Why it exists: the QEMU test checks that the Cortex-M7 image and the host
// build plan the same grasps. Both therefore call run_plan() here, on the same
// generated points, with the same storage type and parameters, and print
// through the same report writer; only the core's build differs.
//
// Memory: OnboardStorage (static, see kBytes) + PlanResult. The capacities are
// chosen so the whole image fits the 256 KiB RAM budget of firmware/mps2/mps2.ld
// with the default 2,000-point sample; docs/onboard.md has the bill.
#pragma once

#include <cstddef>

#include "slicegrasp/plan.hpp"
#include "text.hpp"

#ifndef ONBOARD_MAX_POINTS
#define ONBOARD_MAX_POINTS 2000
#endif

namespace onboard {

constexpr std::size_t kMaxPoints = ONBOARD_MAX_POINTS;  ///< the sample's size cap (build step)
constexpr std::size_t kMaxNodes = kMaxPoints / 5;  ///< bucket 16 on a surface: about P / 6 nodes
/// Bottle 132, apple 184 with the default rates. With the pinch twins
/// (pool.hpp) a pool is up to twice the samplers' count: a 50 mm sphere needs
/// 368, a 40 mm cylinder 240, a 50 mm cube 212. Those exceed this capacity:
/// plan() returns kCapacityExceeded with the size it needs (no overflow), and
/// PoolParams::pinch_twins = false gives the samplers' pool (which misses them).
/// 368 candidates would cost 22.5 KB more RAM than the 5.6 KB left.
constexpr std::size_t kMaxCandidates = 192;
constexpr std::size_t kMaxFacets = 700;          ///< inner-hull facets of one grasp's epsilon(): what the RAM budget leaves

/// The planner's storage: the one line to adapt when PlannerStorage's
/// parameters change.
using OnboardStorage = slicegrasp::PlannerStorage<kMaxPoints, kMaxNodes, kMaxCandidates, kMaxFacets>;

/// How many grasps the report ranks (PlanParams::best_k).
constexpr std::uint32_t kBestK = 4;

/// The compiled-in sample as a PointSet (no normals: they come from k-NN).
slicegrasp::PointSet sample_cloud() noexcept;
/// Default parameters, best_k = kBestK.
slicegrasp::PlanParams plan_params() noexcept;
/// plan() on the sample with the default gripper.
slicegrasp::Status run_plan(OnboardStorage& storage, slicegrasp::PlanResult* out) noexcept;

/// Appends the report's plan lines (key=value, one a line): status, class,
/// counts, the ranked pool indices, and the best grasp's type, found, Q,
/// epsilon, d, advance and four joint angles (rad, 9 decimals).
void write_report(slicegrasp::Status status, const slicegrasp::PlanResult& r, TextBuffer& out) noexcept;

}  // namespace onboard
