// slicegrasp/refine.hpp — section III-D: the final grasp, closed with the
// gripper's real link solids on the object's mesh (libccd), and the
// mesh-collision closing the slicing search replaces (the benchmark baseline).
//
// Why it exists: the slicing search (slicing.hpp) models links as zero-thickness
// segments and the object as its vertices, which is what makes it fast. Once the
// best grasps are known, this module closes the real link shapes on the real
// surface to get the contacts and joint angles the gripper will reach.
//
// Link solids (gripper frame G, see gripper.hpp), all boxes:
//  * palm: |x| <= palm_width/2, |y| <= palm_depth/2, -palm_thickness <= z <= 0;
//  * knuckle of finger f: |x - x_f| <= knuckle_width/2, |y| <= link_width/2,
//    0 <= z <= knuckle_height, x_f = -/+ finger_spacing/2;
//  * proximal / distal link: length along the link, link_width along y, and
//    proximal_thickness / distal_thickness across it. The slice model's
//    segment is the link's inner face (the face that closes onto the object):
//    the solid extends from it away from the other finger. Where only the
//    inner face touches (convex objects, wrapping), thickness does not change
//    the angles; it matters at the fingertips' ends and the links' backs.
// Forward kinematics is gripper.hpp's finger_points().
//
// Object geometry (CollisionObject): a triangle mesh (a view of caller-owned
// vertex and index arrays), or, for a point cloud, spheres of `point_radius`
// around the points. Its elements are culled through an octree (over the
// triangles' centroids, the query box grown by the largest centroid-to-vertex
// distance; for clouds the points' own octree): each grasp first collects the
// elements near the gripper's swept region (CullScratch), each step then tests
// only those whose box meets the moving solid's box, and only those go to
// libccd.
//
// Collision tests are libccd's ccdMPRIntersect and, for the contact points of
// the final pose, ccdMPRPenetration; neither allocates (EPA, which does, is not
// used). tests/test_zero_heap.cpp counts malloc during refinement.
//
// Closing, as the tendon finger closes (tau1 > tau2, k2/k1 > 1): the proximal
// joint rotates (carrying the distal link) from the open pose until the
// proximal or distal solid touches the object, a solid reaches the mid-plane
// x = 0 (where the other finger is), or theta1 reaches its limit; then the
// distal joint rotates until the distal solid touches, reaches x = 0, or theta2
// reaches its limit. Motion is a coarse step (no point of a moving solid moves
// more than min(coarse_step, the thinnest link), so a solid cannot jump over a
// surface), then bisection until the bracket moves no point by more than
// contact_tolerance. The result is the last collision-free angle: the solid is
// within contact_tolerance of the object and never inside it.
//
// Contacts of the final pose: every element within contact_tolerance of a
// solid (the solid grown by the tolerance meets it). Position: the point of
// the triangle nearest the penetration point MPR reports for the grown solid,
// within about 1.5 contact_tolerance of where the surfaces touch (for spheres
// the point itself). Normal: the triangle's face normal, turned to the side
// the contact axis points to (from the object toward the solid: the
// triangle's normal when the solid lies wholly on one side of the triangle's
// plane, else, of the separating-axis theorem's 13 axes of the solid and the
// triangle, the one of least overlap); where the triangle's normal is nearly perpendicular to
// that axis (|cos| < 0.2, more than 78 degrees: an edge or a corner of the
// object pressing on a face of the solid) the axis itself. A degenerate
// triangle (collinear vertices) has no surface and gives no contact. For clouds: the point's normal, or a PCA
// normal turned toward the solid's nearest point. Per link at
// most kMaxContactsPerLink points are kept: the extremes along the four
// diagonals of (along the link, across its width), as in the slice model.
//
// Units: metres, radians. No heap, no exceptions; re-entrant with one
// CullScratch per thread.
#pragma once

#include <cstdint>

#include "slicegrasp/octree.hpp"
#include "slicegrasp/plan.hpp"
#include "slicegrasp/slicing.hpp"
#include "slicegrasp/tendon.hpp"

namespace slicegrasp {

/// A triangle mesh view: vertices (object frame, m) and 3 vertex indices per
/// triangle. Both arrays are caller-owned and must outlive the CollisionObject.
struct TriangleMesh {
  PointSet vertices;
  const std::uint32_t* indices = nullptr;  ///< 3 * num_triangles entries
  std::size_t num_triangles = 0;
};

struct RefineParams {
  /// m, > 0: the final gap bound, and the distance counted as contact.
  Real contact_tolerance = Real(0.1e-3);
  /// m, > 0: the largest motion of any point of a moving solid per coarse step
  /// (capped by the thinnest link's thickness).
  Real coarse_step = Real(2e-3);
  /// m, >= 0: how far refine_grasp() may back off along -z when the start pose
  /// collides, before it rejects the grasp.
  Real max_backoff = Real(20e-3);
  /// neighbours of a PCA normal for clouds without normals, 3..kMaxKnn.
  std::uint32_t normal_k = 12;
  /// libccd's MPR iteration cap (a bound on the work of one test).
  std::uint32_t max_ccd_iterations = 200;
  /// rad, 0..pi/2: contacts where an edge or a corner of a mesh presses on
  /// a face of a solid, as SliceParams::edge_angle. Below pi/2, a triangle
  /// contact whose normal departs from the solid's contact axis by more than
  /// this angle, and whose plane cuts the solid deeper than the contact does
  /// plus contact_tolerance, takes the axis (the solid's face normal, or the
  /// common normal of two crossing edges). Always, a triangle whose normal
  /// lies more than 78.5 degrees (acos 0.2) from the axis takes the axis. A point cloud's contacts keep their normals whatever
  /// the angle. pi/2 (the default) keeps every other triangle's normal.
  Real edge_angle = kMaxEdgeAngle;
};

/// The most coarse steps one sweep may take (a joint across its range to
/// its upper limit, the back-off, close_on_mesh()'s advance). The default
/// gripper and params need about 150 per joint; a bound so that a thin link or
/// a tiny coarse_step is an error, not a run of hours.
inline constexpr std::uint32_t kMaxSweepSteps = 65536;

/// Whether refine_grasp() / close_on_mesh() / refine_plan() accept this gripper
/// and these params: gripper.validate(); contact_tolerance, coarse_step > 0;
/// max_backoff >= 0; normal_k in 3..kMaxKnn; max_ccd_iterations > 0; both link
/// thicknesses > 0 (the solids need a body: a link of zero thickness passes
/// through a surface between two poses); each joint's range x the reach of its
/// moving solids / min(coarse_step, thinnest link) <= kMaxSweepSteps (the
/// whole range, hi - lo: close_on_mesh() may start anywhere in it), and
/// max_backoff / coarse_step <= kMaxSweepSteps. kOk, or kInvalidArgument with
/// *why (when not null) naming the first problem (a static string).
Status check_refine(const GripperModel& gripper, const RefineParams& params, const char** why = nullptr) noexcept;

/// What refine_grasp() found at the slice model's start pose.
enum class StartPose : std::uint8_t {
  kClear = 0,      ///< no solid inside the object: touching within the tolerance (for
                   ///< clouds: no point deeper than about the tolerance in a solid) is clear
  kBackedOff = 1,  ///< a solid was inside the object; backed off along -z by backoff_m
  kRejected = 2,   ///< still inside after max_backoff: no refined grasp
};
const char* to_string(StartPose s) noexcept;

/// Which solid, for reports. Values follow Link, plus the two knuckles.
enum class Solid : std::uint8_t {
  kNone = 0,
  kPalm = 1,
  kKnuckle0 = 2,
  kKnuckle1 = 3,
  kProximal0 = 4,
  kDistal0 = 5,
  kProximal1 = 6,
  kDistal1 = 7,
};
const char* to_string(Solid s) noexcept;

struct RefineReport {
  StartPose start = StartPose::kClear;
  /// m moved along -z from the slice pose: 0 when no solid meets the object
  /// there. A solid that only touches it (within the tolerance: kClear) is
  /// also freed, by the shift that separates it; where the approach runs
  /// along the surface that shift exceeds the tolerance (0.25 mm seen on a
  /// cylinder with contact_tolerance 0.1 mm).
  Real backoff_m = Real(0);
  Solid start_collider = Solid::kNone;  ///< the first solid found inside, when not clear
  Real slice_theta[2][2] = {{0, 0}, {0, 0}};  ///< the slice model's angles, rad
  Real delta_theta[2][2] = {{0, 0}, {0, 0}};  ///< refined - slice, rad
  Real max_abs_delta = Real(0);    ///< largest |delta_theta|, rad
  std::uint32_t elements_culled = 0;  ///< elements near the swept region
  std::uint32_t steps = 0;            ///< poses tested (coarse steps and bisections)
  std::uint32_t ccd_calls = 0;        ///< libccd tests run
};

/// Culled elements of one grasp, in the gripper frame. Capacity: MaxCulled
/// elements; more near the gripper is kCapacityExceeded (never a silent cut).
struct CulledElement {
  Vec3 v[3];     ///< triangle vertices, G frame, m (a sphere: v[0] centre)
  Vec3 lo, hi;   ///< its box, G frame, m
  std::uint32_t id;  ///< triangle index, or point index for spheres
};

class CullScratch {
 public:
  CullScratch(const CullScratch&) = delete;
  CullScratch& operator=(const CullScratch&) = delete;
  Span<CulledElement> elements;
  Span<PointIndex> query;  ///< octree query buffer, same capacity

 protected:
  CullScratch(Span<CulledElement> e, Span<PointIndex> q) noexcept : elements(e), query(q) {}
  ~CullScratch() = default;
};

namespace detail {
template <std::size_t N>
struct CullArrays {
  CulledElement elements[N];
  PointIndex query[N];
};
}  // namespace detail

template <std::size_t MaxCulled>
class CullStorage final : private detail::CullArrays<MaxCulled>, public CullScratch {
  using A = detail::CullArrays<MaxCulled>;

 public:
  static constexpr std::size_t kBytes = sizeof(A);
  CullStorage() noexcept
      : CullScratch(Span<CulledElement>(A::elements, MaxCulled), Span<PointIndex>(A::query, MaxCulled)) {}
};

/// The object as collision geometry: a mesh with an octree over its triangles'
/// centroids, or a point cloud's octree with a sphere radius.
class CollisionObjectBase {
 public:
  CollisionObjectBase(const CollisionObjectBase&) = delete;
  CollisionObjectBase& operator=(const CollisionObjectBase&) = delete;

  /// Triangles. Errors: kInvalidArgument (bad view, an index >= vertex count,
  /// a non-finite vertex), kEmptyInput (no triangle), kCapacityExceeded (more
  /// triangles than this object holds, or the centroid octree's nodes). The
  /// mesh arrays must outlive this object. Degenerate (zero-area) triangles
  /// are kept: they still bound the surface.
  Status build_mesh(const TriangleMesh& mesh, const OctreeParams& params = {}) noexcept;
  /// Spheres of `radius` (m, > 0) around the points of a built octree (which
  /// must outlive this object). Errors: kInvalidArgument, kEmptyInput.
  Status build_points(const OctreeBase& points, Real radius) noexcept;

  bool built() const noexcept { return tree_ != nullptr; }
  bool is_mesh() const noexcept { return mesh_.indices != nullptr; }
  const TriangleMesh& mesh() const noexcept { return mesh_; }
  const OctreeBase* tree() const noexcept { return tree_; }
  /// Largest distance from an element's octree point to any of its points, m.
  Real element_radius() const noexcept { return radius_; }
  std::size_t capacity_triangles() const noexcept { return max_triangles_; }

 protected:
  CollisionObjectBase(OctreeBase& centroid_tree, Real* centroids, std::size_t max_triangles) noexcept
      : centroid_tree_(centroid_tree), centroids_(centroids), max_triangles_(max_triangles) {}
  ~CollisionObjectBase() = default;

 private:
  OctreeBase& centroid_tree_;
  Real* centroids_;
  std::size_t max_triangles_;
  const OctreeBase* tree_ = nullptr;
  TriangleMesh mesh_{};
  Real radius_ = Real(0);
};

namespace detail {
template <std::size_t T, std::size_t N>
struct CollisionArrays {
  Octree<T, N> centroid_tree;
  Real centroids[3 * T];
};
}  // namespace detail

/// Storage for up to MaxTriangles triangles (MaxNodes centroid-octree nodes).
/// Point clouds use none of it. Put it in static storage.
template <std::size_t MaxTriangles, std::size_t MaxNodes>
class CollisionObject final : private detail::CollisionArrays<MaxTriangles, MaxNodes>,
                              public CollisionObjectBase {
  using A = detail::CollisionArrays<MaxTriangles, MaxNodes>;

 public:
  static constexpr std::size_t kBytes = sizeof(A);
  CollisionObject() noexcept : CollisionObjectBase(A::centroid_tree, A::centroids, MaxTriangles) {}
};

/// Refines one grasp of the slice model (`slice`, e.g. PlanResult::best[i].contacts;
/// its pose and angles are the start): checks the start pose (StartPose),
/// closes the fingers with the link solids and recomputes the contacts into
/// *out (pose, advance, theta, stop, contacts, outcome, type: as slicing.hpp
/// defines them; Contact::point is the contact triangle's vertex nearest the
/// contact, or the sphere's point). A rejected start gives outcome
/// kStartCollision and no contacts. Errors: kInvalidArgument (check_refine()
/// refuses the gripper or params, object not built, non-finite pose, a pose
/// rotation that is not one (is_rotation() in types.hpp), null out/report),
/// kCapacityExceeded (more elements near the gripper than scratch holds).
/// Cost: O(elements near the gripper) per tested pose; about
/// (reach x angle range / step + log2(step / tolerance)) poses per joint.
Status refine_grasp(const CollisionObjectBase& object, const GripperModel& gripper,
                    const GraspContacts& slice, const RefineParams& params, CullScratch& scratch,
                    GraspContacts* out, RefineReport* report) noexcept;

/// The mesh-collision way of getting a candidate's contacts (GraspIt!'s
/// approach-then-close with step and bisection), as the baseline the slicing
/// search replaces: from the candidate's start pose, a start pose inside the
/// object is kStartCollision; otherwise the gripper advances along +z (not for
/// fixed_standoff) until a solid touches or max_advance, then closes as
/// refine_grasp() does. Same errors and output as refine_grasp(), and
/// kInvalidArgument for a max_advance < 0, not finite, or above
/// kMaxSweepSteps coarse steps, and for open angles outside the joint limits.
Status close_on_mesh(const CollisionObjectBase& object, const GripperModel& gripper,
                     const GraspCandidate& candidate, const RefineParams& params,
                     CullScratch& scratch, GraspContacts* out, RefineReport* report) noexcept;

/// One refined grasp of a plan: the final contacts and angles, how far they
/// moved from the slice model, the quality recomputed from them, and the
/// tendon command that reaches them.
struct RefinedGrasp {
  GraspContacts contacts;   ///< refined (outcome kBothFingers when usable)
  RefineReport report;
  /// Quality of the refined contacts (exact epsilon: no ranking shortcut), with
  /// the plan's cog and rho; valid when the outcome is kBothFingers.
  GraspQuality quality;
  bool quality_valid = false;
  Status quality_status = Status::kOk;  ///< evaluate_grasp()'s status when it failed
  TendonCommand tendon;     ///< valid when tendon_valid
  bool tendon_valid = false;
};

/// Refines plan->best[0 .. count) (count = min(out.size, plan.num_best)) with
/// refine_grasp(), evaluates each refined grasp's quality with `params.quality`
/// (ranking shortcut off) on `storage`'s hull and wrench pools, and computes
/// its tendon command for `calibration`. *refined = count. kInvalidArgument for a
/// plan_result.num_best above kMaxBest (a damaged result), else the same errors as
/// refine_grasp(); a hull failure of one grasp is its quality_status, not an
/// error.
Status refine_plan(const CollisionObjectBase& object, const GripperModel& gripper,
                   const PlanParams& params, const PlanResult& plan_result,
                   const RefineParams& refine, const EncoderCalibration& calibration,
                   PlannerScratch& storage, CullScratch& scratch, Span<RefinedGrasp> out,
                   std::size_t* refined) noexcept;

}  // namespace slicegrasp
