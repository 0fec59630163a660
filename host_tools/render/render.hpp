// host_tools/render/render.hpp — pictures of a plan: an SVG of a grasp's slice
// in the finger plane (like the paper's figs. 5 and 7) and a self-contained
// HTML page with a 3-D view a person can rotate (object points, the gripper at
// the best grasps, the sampled approach directions).
//
// Frames and units: the SVG is drawn in the gripper frame G of gripper.hpp at
// the grasp's final pose (GraspContacts::pose), x to the right and z (the
// approach direction) up, in millimetres (1 SVG unit = 1 mm). The HTML view is
// in the object frame, millimetres, centred on the object's centroid.
//
// SVG elements a reader (or a test) can find: <g id="points"> with one
// <circle class="point"> per object point inside the finger slab (|y| <=
// link_width / 2), <rect id="palm">, two <rect class="knuckle">, four <line
// class="link proximal|distal" data-finger="0|1">, one <circle
// class="contact" data-link="..."> and one <path class="cone"> (the friction
// cone's two edges, half-angle atan(mu), projected into the plane) per
// contact, and a <text id="title">.
//
// The HTML page has no external resource (no network, no file besides
// itself): the points (at most max_points, every k-th), the grasps and the
// approach directions are inlined as JSON and drawn on a <canvas> by an
// inline script (drag to rotate, wheel to zoom).
//
// Preconditions: `grasp` < result.num_best; points is the PointSet the plan
// ran on. Host only (allocates).
#pragma once

#include <cstddef>
#include <string>

#include "slicegrasp/plan.hpp"

namespace slicegrasp {
namespace render {

struct RenderInput {
  PointSet points;
  GripperModel gripper;
  const PlanResult* result = nullptr;
  Span<const GraspCandidate> pool;  ///< the plan's pool (approach directions); may be empty
  Real mu = Real(0.5);              ///< friction coefficient of the cones
  std::string title;
};

/// The SVG of grasp `grasp` (0 = best). Throws std::invalid_argument when
/// there is no such grasp.
std::string slice_svg(const RenderInput& in, std::size_t grasp = 0);

/// The HTML page (best `grasps` grasps drawn, at most `max_points` points).
std::string view_html(const RenderInput& in, std::size_t grasps = 5, std::size_t max_points = 20000);

}  // namespace render
}  // namespace slicegrasp
