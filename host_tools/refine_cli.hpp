// host_tools/refine_cli.hpp — the command line's refinement step (issue #5):
// the best grasps of a plan closed with the real link solids on the object's
// triangles (or, for point clouds, spheres around its points), their quality
// recomputed, and the tendon command the driver will send.
//
// Host only (heap and exceptions at the edges); the core's refine_plan() runs
// on static storage. Units: metres, radians; frames: the object frame of the
// loaded file (after --scale / --units).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slicegrasp/refine.hpp"

namespace slicegrasp {
namespace cli {

/// Capacity of the command line's collision object (triangles). A mesh with
/// more triangles is refined on its points instead, and the output says so.
constexpr std::size_t kMaxRefineTriangles = 1u << 20;
/// Elements near one grasp's gripper (CullStorage capacity).
constexpr std::size_t kMaxRefineCulled = 1u << 18;

struct RefineOptions {
  bool enabled = true;
  RefineParams params;
  Real point_radius = Real(0.0005);  ///< m, spheres around cloud points
  EncoderCalibration calibration;
};

struct RefineOutput {
  bool ran = false;
  std::string surface;          ///< "mesh" or "points"
  std::string note;             ///< why the points were used for a mesh, when they were
  std::size_t triangles = 0;    ///< triangles in the collision object (mesh)
  double seconds = 0;
  std::vector<RefinedGrasp> grasps;  ///< one per best grasp, same order
};

/// Refines result.best[0 .. num_best). `triangles`: 9 coordinates per triangle
/// (metres, object frame); empty for point clouds. `points`: the plan's octree
/// (built by plan()). Throws std::runtime_error naming the core status when
/// refinement fails (e.g. more elements near one grasp than kMaxRefineCulled).
RefineOutput refine_best(const std::vector<double>& triangles, const OctreeBase& points,
                         const GripperModel& gripper, const PlanParams& params, const PlanResult& result,
                         PlannerScratch& storage, const RefineOptions& options);

/// The `refined` block of one grasp (host_tools/JSON_SCHEMA.md).
nlohmann::ordered_json refined_json(const RefinedGrasp& r, const RefineOptions& options);

/// Human summary lines of the refinement, one per grasp.
void print_refined(std::ostream& o, const RefineOutput& out);

}  // namespace cli
}  // namespace slicegrasp
