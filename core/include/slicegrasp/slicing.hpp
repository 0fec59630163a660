// slicegrasp/slicing.hpp — Algorithm 1: the object-slicing contact search.
//
// Why it exists: it turns one candidate of the pool into the contacts and joint
// angles the real tendon finger would reach, without any mesh collision test.
//
// For a candidate (gripper frame G, see gripper.hpp):
//  1. Slice: the search considers the points of the region |y| <= w/2 around
//     the finger plane (w = max(palm_depth, link_width)), |x| <= what the palm
//     and the fingers can reach, and z (in the start pose) from
//     -(palm_thickness + contact_tolerance) to max_advance + knuckle_height +
//     proximal_length + distal_length. Every later step works on their
//     projections (x, z) on the finger plane; contacts keep the true 3-D points.
//     Each step below is one branch-and-bound search of the octree: a node is
//     entered only when a lower bound of the step's value over its box can
//     still beat the best point found so far, so most of the slab is never
//     touched. The answers are those of a linear scan of the region (ties go
//     to the smaller point index); tests/test_slicing.cpp checks that against
//     an independent brute force.
//  2. Palm/knuckles: the gripper advances along +z until the front formed by the
//     palm face (z = 0, |x| <= palm_width/2), the knuckle tops (z =
//     knuckle_height) and the open fingers' links (zero-thickness segments
//     translated along z) first touches a point: the advance is the smallest
//     gap over the points under that front, capped by the candidate's
//     max_advance. A point under the front by more than the tolerance (or
//     inside the palm's body) is a start collision. 3-D small candidates keep
//     their fixed standoff instead.
//  3. Each finger, proximal then distal, as the tendon closes it (tau1 > tau2,
//     k2/k1 > 1): the proximal joint rotates (carrying the distal link rigidly)
//     until the proximal or the distal link first touches a point or theta1
//     reaches its limit; then the distal joint rotates until the distal link
//     touches or theta2 reaches its limit. Links are segments of their real
//     length and zero thickness. The first-touch angle is exact: per point a
//     closed form (the point's polar angle about the joint; for the distal
//     link during the proximal phase, the root of a quadratic), never stepping.
//  4. Contacts: a link touches the object when a point lies within
//     `contact_tolerance` of it in the final pose; its contact patch is the
//     points within `patch_tolerance` (0.05 mm) of its closest point, so a
//     face lying flat on the link is a patch and a curved surface, which only
//     comes near the link, gives its touching point. Per link the patch is
//     represented by at most
//     kMaxContactsPerLink points: the extremes along the four diagonals of
//     (along the link, across its width), duplicates removed, so a flat patch
//     yields its four corners, a line across the link its two ends, and a
//     curved surface its single touching point.
// Normals: the PointSet's own when it has them; otherwise PCA of the
// `normal_k` nearest neighbours, oriented against the link's motion (out of
// the object, toward the link).
//
// Both fingers close in the same plane, toward each other. A joint also stops
// when a link of its finger reaches the mid-plane x = 0 (stop reason
// kMetOtherFinger): with both fingers closing alike that is where they meet,
// so the links never pass through each other. If the final links still cross
// by more than 1 um (fingers closed very unequally), the grasp is rejected as
// kFingersCollide; links that only touch (both fingers on the mid-plane, a hair
// past it after rounding) do not collide.
//
// A joint that cannot move at all because a point already rests on its link
// on the closing side is "blocked"; one stopped by a point is "touched"; one
// that ran to its upper limit "reached limit".
#pragma once

#include <array>

#include "slicegrasp/config.hpp"
#include "slicegrasp/octree.hpp"
#include "slicegrasp/pool.hpp"

namespace slicegrasp {

enum class Link : std::uint8_t {
  kPalm = 0,  ///< palm face and knuckle tops
  kProximal0 = 1,
  kDistal0 = 2,
  kProximal1 = 3,
  kDistal1 = 4,
};
const char* to_string(Link l) noexcept;

enum class JointStop : std::uint8_t {
  kTouched = 0,       ///< stopped by a contact on its link (or a link it carries)
  kReachedLimit = 1,  ///< ran to its upper joint limit
  kBlocked = 2,       ///< could not move: a point already rests on the closing side
  kMetOtherFinger = 3,  ///< a link reached the mid-plane x = 0, where the mirrored finger is
};
const char* to_string(JointStop s) noexcept;

enum class GraspType : std::uint8_t {
  kNone = 0,        ///< a finger has no contact: not a grasp
  kEnveloping = 1,  ///< contacts on the palm or a proximal link (wrapping)
  kFingertip = 2,   ///< contacts only on the distal links
};
const char* to_string(GraspType t) noexcept;

/// Why a candidate produced no usable grasp (kOk when contacts were found on
/// both fingers).
enum class Outcome : std::uint8_t {
  kBothFingers = 0,     ///< both fingers touch the object
  kOneFinger = 1,       ///< only one finger touches
  kNoFingerContact = 2, ///< no finger touches (the object slipped between)
  kEmptySlice = 3,      ///< the slab holds no point of the object
  kStartCollision = 4,  ///< a point lies behind the gripper's front at the start
  kFingersCollide = 5,  ///< the closed fingers' links cross each other (by > 1 um)
};
const char* to_string(Outcome o) noexcept;

struct Contact {
  Vec3 position = Vec3::Zero();  ///< the true 3-D point, object frame, m
  /// Unit contact normal, object frame, pointing out of the object. From
  /// find_contacts(): the surface normal at the point (the PointSet's, or
  /// estimated; the link's reversed motion where no estimate exists), except
  /// where an edge or a corner of the object presses on the link's face and
  /// SliceParams::edge_angle is below pi/2: there the link face's normal,
  /// reversed, along which a flat link pushes on an edge. From the
  /// refinement (refine.hpp): a triangle's normal or the contact axis, or a
  /// point's normal.
  Vec3 normal = Vec3::Zero();
  PointIndex point = 0;          ///< index in the PointSet
  Link link = Link::kPalm;
  Real along = Real(0);          ///< m from the link's joint (palm: x in G)
};

/// rad: the largest SliceParams::edge_angle / RefineParams::edge_angle (pi/2).
inline constexpr Real kMaxEdgeAngle = Real(1.57079632679489662);

struct SliceParams {
  Real contact_tolerance = Real(0.5e-3);  ///< m, > 0: distance counted as touching
  /// m, 0 <= patch_tolerance <= contact_tolerance: a touching link's patch is
  /// the points within this distance of its closest point.
  Real patch_tolerance = Real(0.05e-3);
  std::uint32_t normal_k = 12;            ///< neighbours for normals, 3..kMaxKnn
  /// rad, 0..pi/2: contacts where an edge or a corner of the object presses
  /// on a link's face. A contact whose object normal departs from the link
  /// face's normal by more than this angle, and whose tangent plane cuts the
  /// link's face deeper than contact_tolerance, takes the face's normal: a
  /// flat link pushes on an edge along its own normal (Contact::normal).
  /// pi/2 (kMaxEdgeAngle, the default) turns this off: every contact keeps
  /// its object normal. 25 degrees (0.436) lies below the 45 degrees at a
  /// box's edge and leaves the plan of the bundled bottle's vertices without
  /// normals as it is (at 20 degrees and below, their normals estimated on
  /// its faceted mesh start to count as edges);
  /// docs/design.md, "Contacts on edges", says what it changes and why it
  /// is not the default.
  Real edge_angle = kMaxEdgeAngle;
};

/// Result of one candidate. Joint arrays are [finger][0 = proximal, 1 = distal].
struct GraspContacts {
  Pose pose;                        ///< gripper frame after the advance
  Real advance = Real(0);           ///< m moved along z from the start
  Real theta[2][2] = {{0, 0}, {0, 0}};  ///< final joint angles, rad
  JointStop stop[2][2] = {{JointStop::kReachedLimit, JointStop::kReachedLimit},
                          {JointStop::kReachedLimit, JointStop::kReachedLimit}};
  bool palm_contact = false;
  Outcome outcome = Outcome::kEmptySlice;
  GraspType type = GraspType::kNone;
  std::uint8_t num_contacts = 0;
  std::array<Contact, kMaxContactsPerGrasp> contacts{};
  /// Points the search evaluated, over all its stages (a point can count
  /// more than once): a measure of how much the octree pruned.
  std::uint32_t points_tested = 0;
  /// The contact stage traversed the octree itself, because the points the
  /// advance and the closing phases set aside for it did not suffice (a
  /// buffer of 32 points per link filled, a band had to widen, the gripper
  /// started inside the object by less than the contact tolerance, or the
  /// palm is thinner than it). Same contacts either way; only the cost differs.
  bool contact_traversal = false;
};

/// Runs steps 1-4 for one candidate on the octree's points.
/// Errors: kInvalidArgument (bad gripper or params, non-finite pose or
/// max_advance, a pose rotation that is not one (is_rotation(): |R^T R - I| >
/// 1e-4 or det R <= 0), an open angle outside its joint's limits, out null, a contact
/// point whose given normal is not finite or is zero),
/// kEmptyInput (octree not built). Geometric failures are not errors: they are
/// out->outcome. Needs no scratch: the searches run on the octree with a
/// bounded stack (about 4 KiB with double: the traversal stack of
/// 8 * kOctreeMaxDepth + 1 entries, five 32-entry buffers of points set aside
/// for the contact stage and a 32-entry patch buffer).
/// Cost: each stage visits only the octree nodes whose bound can still win, so
/// typically far fewer than the s points of the slab (out->points_tested says
/// how many); worst case O(n) per stage. Plus a kNN query per contact when the
/// cloud has no normals. Re-entrant.
Status find_contacts(const OctreeBase& tree, const GripperModel& gripper,
                     const GraspCandidate& candidate, const SliceParams& params,
                     GraspContacts* out) noexcept;

/// Counts over a pool.
struct PoolSummary {
  std::size_t candidates = 0;
  std::size_t both_fingers = 0;
  std::size_t one_finger = 0;
  std::size_t no_finger_contact = 0;
  std::size_t empty_slice = 0;
  std::size_t start_collision = 0;
  std::size_t fingers_collide = 0;
  std::size_t enveloping = 0;
  std::size_t fingertip = 0;
  std::size_t max_points_tested = 0;  ///< largest GraspContacts::points_tested
  std::size_t contact_traversals = 0; ///< results with GraspContacts::contact_traversal

  /// Counts one result.
  void add(const GraspContacts& r) noexcept;
};

/// Runs find_contacts over `pool`, writing results[i] for pool[i] (results.size
/// >= pool.size, else kCapacityExceeded before any work) and counting outcomes.
/// Stops at the first error and returns it.
Status find_contacts_for_pool(const OctreeBase& tree, const GripperModel& gripper,
                              Span<const GraspCandidate> pool, const SliceParams& params,
                              Span<GraspContacts> results,
                              PoolSummary* summary) noexcept;

}  // namespace slicegrasp
