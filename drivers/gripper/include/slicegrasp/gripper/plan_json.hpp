// slicegrasp/gripper/plan_json.hpp — one grasp of a `slicegrasp plan --json` file.
//
// Why it exists: the mock needs the grasp's pose and object file (to place the
// object), the host driver its joint angles; both read the planner's JSON
// (host_tools/JSON_SCHEMA.md, schema slicegrasp.plan/1). Host-only: throws
// std::runtime_error with "FILE: problem" on any failure.
#pragma once
#include <string>

#include "slicegrasp/gripper.hpp"

namespace slicegrasp {
namespace gripper {

struct PlannedGrasp {
  std::string object_file;  ///< `file` as written (relative to the planner's working directory)
  double scale = 1.0;       ///< file units to metres, finite, > 0
  int rank = 1;
  Pose pose;                ///< gripper frame after the advance, object frame; R a rotation (is_rotation()), t finite, m
  double theta[2][2] = {{0, 0}, {0, 0}};  ///< joints_rad, rad [finger][proximal, distal], finite
  std::string stops[2][2];
  bool found = false;
  /// The grasp's `refined` block (the joints closed on the mesh, issue #5):
  /// present when the planner refined it and both fingers touch there.
  bool has_refined = false;
  double refined_theta[2][2] = {{0, 0}, {0, 0}};  ///< refined.joints_rad
  double refined_tendon_m[2] = {0, 0};            ///< refined.tendon.displacement_m
};

/// Reads grasp `rank` (1 = best) of a plan file. A `refined` block that is
/// null, or whose outcome is not "both fingers", leaves has_refined false.
/// Throws "FILE: problem" for a missing field, a scale that is not finite and
/// > 0, a pose R that is not a rotation, or a non-finite t or joint angle.
PlannedGrasp load_planned_grasp(const std::string& json_path, int rank = 1);

}  // namespace gripper
}  // namespace slicegrasp
