// Mesh refinement (section III-D) against closed-form contact angles, the
// slice model, and start poses inside the object.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include "slicegrasp/plan.hpp"
#include "slicegrasp/refine.hpp"
#include "support/meshes.hpp"
#include "support/precision.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {

CollisionObject<200000, 100000> g_object;
CullStorage<100000> g_cull;
PlannerStorage<50000, 25000, 2000, 20000> g_planner;
PlanResult g_plan;
Octree<50000, 25000> g_points;

// The closed finger's first-touch angle of a line through joint j (x, z) on a
// circle of radius r at c: the largest-root branch of
//   (c - j) . n(phi) = r,  n(phi) = (cos phi, -sin phi)   (finger 0)
// i.e. |d| cos(phi + atan2(dz, dx)) = r.
Real tangent_angle(const Vec2& j, const Vec2& c, Real r) {
  const Vec2 d = c - j;
  return std::acos(r / d.norm()) - std::atan2(d.y(), d.x());
}

GraspCandidate fixed_candidate(const GripperModel& g, const Pose& pose) {
  GraspCandidate c;
  c.start = pose;
  c.theta1_open = g.finger.open_proximal;
  c.theta2_open = g.finger.open_distal;
  c.fixed_standoff = true;
  c.max_advance = 0;
  return c;
}

GraspContacts slice_at(const Pose& pose) {
  GraspContacts s;
  s.pose = pose;
  return s;
}

int count_on(const GraspContacts& r, Link l) {
  int n = 0;
  for (std::size_t i = 0; i < r.num_contacts; ++i) n += r.contacts[i].link == l ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("refine: closing on a cylinder gives the closed-form tangent angles") {
  GripperModel g = default_gripper();
  g.finger.distal_length = Real(0.015);  // so the distal tip wraps without reaching x = 0
  REQUIRE(g.validate() == Status::kOk);
  const Real R = Real(0.025), zc = Real(0.05);
  const int segments = 720;
  const sgtest::Mesh m = sgtest::cylinder_y(R, Real(0.06), Vec3(0, 0, zc), segments, 4);
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  // the polygon's faces lie up to the sagitta inside the circle
  const Real sag = R * (1 - std::cos(Real(3.141592653589793) / segments));
  const RefineParams prm;
  const Real tol = prm.contact_tolerance;

  const Vec2 c(0, zc);
  const FingerPoints open = finger_points(g, 0, g.finger.open_proximal, g.finger.open_distal);
  const Real t1 = tangent_angle(open.proximal_joint, c, R);
  const Real along1 = (c - open.proximal_joint).dot(Vec2(std::sin(t1), std::cos(t1)));
  REQUIRE(along1 > 0);
  REQUIRE(along1 < g.finger.proximal_length);  // a proximal contact

  for (int mode = 0; mode < 2; ++mode) {
    CAPTURE(mode);
    GraspContacts r;
    RefineReport rep;
    if (mode == 0) {
      REQUIRE(close_on_mesh(g_object, g, fixed_candidate(g, Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
    } else {
      REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
      CHECK(rep.start == StartPose::kClear);
      CHECK(rep.backoff_m == 0);
    }
    REQUIRE(r.outcome == Outcome::kBothFingers);
    CHECK(r.type == GraspType::kEnveloping);
    for (int f = 0; f < 2; ++f) {
      CAPTURE(f);
      // never inside (up to the faces' sagitta), and within the tolerance of touching
      CHECK(r.theta[f][0] <= t1 + sag / along1 + 1e-9);
      CHECK(r.theta[f][0] >= t1 - (tol + sag) / along1);
      CHECK(r.stop[f][0] == JointStop::kTouched);
      // the distal phase, from the refined proximal angle
      const FingerPoints p = finger_points(g, 0, r.theta[f][0], 0);
      const Real psi = tangent_angle(p.distal_joint, c, R);
      const Real along2 = (c - p.distal_joint).dot(Vec2(std::sin(psi), std::cos(psi)));
      REQUIRE(along2 > 0);
      REQUIRE(along2 < g.finger.distal_length);
      const Real t2 = psi - r.theta[f][0];
      CHECK(r.theta[f][1] <= t2 + sag / along2 + 1e-9);
      CHECK(r.theta[f][1] >= t2 - (tol + sag) / along2);
      CHECK(r.stop[f][1] == JointStop::kTouched);
    }
    CHECK(count_on(r, Link::kProximal0) >= 1);
    CHECK(count_on(r, Link::kDistal0) >= 1);
    CHECK(count_on(r, Link::kProximal1) >= 1);
    CHECK(count_on(r, Link::kDistal1) >= 1);
    CHECK(count_on(r, Link::kPalm) == 0);
    for (std::size_t i = 0; i < r.num_contacts; ++i) {
      const Contact& ct = r.contacts[i];
      const Vec3 radial(ct.position.x(), 0, ct.position.z() - zc);
      CHECK(std::abs(radial.norm() - R) <= sag + 1e-9);          // on the surface
      CHECK(ct.normal.dot(radial.normalized()) > Real(0.999));   // outward, radial
      CHECK(std::abs(ct.position.y()) <= g.finger.link_width / 2 + tol);
    }
  }
}

TEST_CASE("refine: closing on a box gives the closed-form edge and face angles") {
  // A gripper wide enough that the box's top edge stops the proximal link and the
  // distal tip comes down on the top face before either reaches x = 0.
  GripperModel g = default_gripper();
  g.finger_spacing = Real(0.12);
  g.palm_width = Real(0.16);
  g.finger.proximal_length = Real(0.04);
  g.finger.distal_length = Real(0.025);
  REQUIRE(g.validate() == Status::kOk);
  const Real a = Real(0.04), z0 = Real(0.005), z1 = Real(0.04);
  // long along y: no vertex lies in the finger's slab (the slice model sees nothing)
  const sgtest::Mesh m = sgtest::box_mesh(Vec3(-a, -0.06, z0), Vec3(a, 0.06, z1));
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  const RefineParams prm;
  const Real tol = prm.contact_tolerance;

  const FingerPoints open = finger_points(g, 0, g.finger.open_proximal, 0);
  const Vec2 edge(-a, z1);
  const Vec2 d = edge - open.proximal_joint;
  const Real t1 = std::atan2(d.x(), d.y());  // the inner face passes through the edge
  const Real along1 = d.norm();
  REQUIRE(along1 < g.finger.proximal_length);

  GraspContacts r;
  RefineReport rep;
  REQUIRE(close_on_mesh(g_object, g, fixed_candidate(g, Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
  REQUIRE(r.outcome == Outcome::kBothFingers);
  for (int f = 0; f < 2; ++f) {
    CAPTURE(f);
    CHECK(r.theta[f][0] <= t1 + 1e-9);
    CHECK(r.theta[f][0] >= t1 - tol / along1);
    // the distal tip (inner corner) reaches the top face z = z1
    const FingerPoints p = finger_points(g, 0, r.theta[f][0], 0);
    const Real psi = std::acos((z1 - p.distal_joint.y()) / g.finger.distal_length);
    const Real t2 = psi - r.theta[f][0];
    const Real lever = g.finger.distal_length * std::sin(psi);  // tip height per radian
    CHECK(r.theta[f][1] <= t2 + 1e-9);
    CHECK(r.theta[f][1] >= t2 - tol / lever);
    CHECK(r.stop[f][0] == JointStop::kTouched);
    CHECK(r.stop[f][1] == JointStop::kTouched);
  }
  // contacts: the edge on each proximal, the top face under each tip
  for (std::size_t i = 0; i < r.num_contacts; ++i) {
    const Contact& ct = r.contacts[i];
    CAPTURE(static_cast<int>(ct.link));
    if (ct.link == Link::kProximal0 || ct.link == Link::kProximal1) {
      // on the edge, to 1.5 tolerances (the face point nearest MPR's
      // penetration point of the grown box, whose corners reach sqrt(2) tol)
      CHECK(std::abs(std::abs(ct.position.x()) - a) <= 1.5 * tol);
      CHECK(std::abs(ct.position.z() - z1) <= 1.5 * tol);
      // outward: in the edge's normal cone, between the side face's normal
      // and the top face's (the normal of the top face's triangles was turned
      // toward the link's centre, below the top face: into the box)
      const Real side = ct.position.x() < 0 ? Real(-1) : Real(1);
      CHECK(ct.normal.z() >= -1e-6);
      CHECK(side * ct.normal.x() >= -1e-6);
      CHECK(std::abs(ct.normal.y()) <= 1e-6);
    } else if (ct.link == Link::kDistal0 || ct.link == Link::kDistal1) {
      CHECK(std::abs(ct.position.z() - z1) <= 1e-9);
      CHECK(ct.normal.z() > Real(0.999));  // the top face's outward normal
    }
  }
  CHECK(count_on(r, Link::kProximal0) >= 1);
  CHECK(count_on(r, Link::kDistal1) >= 1);

  // The slice model on the box's 8 vertices finds no contact at all: none lies
  // in the finger slab. This is the sparse-mesh limitation refinement removes.
  REQUIRE(g_points.build(m.points()) == Status::kOk);
  GraspContacts s;
  REQUIRE(find_contacts(g_points, g, fixed_candidate(g, Pose{}), SliceParams{}, &s) == Status::kOk);
  CHECK(s.outcome == Outcome::kEmptySlice);
}

TEST_CASE("refine: a start pose inside the object is detected, backed off or rejected") {
  const GripperModel g = default_gripper();
  const Real depth = Real(0.003);
  // the palm face (z = 0) is 3 mm inside a box whose bottom is at z = -3 mm
  const sgtest::Mesh m = sgtest::box_mesh(Vec3(-0.02, -0.05, -depth), Vec3(0.02, 0.05, 0.03));
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  RefineParams prm;
  GraspContacts r;
  RefineReport rep;

  REQUIRE(close_on_mesh(g_object, g, fixed_candidate(g, Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
  CHECK(r.outcome == Outcome::kStartCollision);
  CHECK(rep.start_collider == Solid::kPalm);

  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
  CHECK(rep.start == StartPose::kBackedOff);
  CHECK(rep.start_collider == Solid::kPalm);
  CHECK(rep.backoff_m >= depth);
  CHECK(rep.backoff_m <= depth + prm.contact_tolerance / 2 + 1e-12);
  CHECK(r.pose.t.z() == doctest::Approx(-rep.backoff_m));
  CHECK(r.palm_contact);  // it rests on the face it backed off from
  CHECK(count_on(r, Link::kPalm) >= 1);

  prm.max_backoff = Real(0.002);
  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
  CHECK(rep.start == StartPose::kRejected);
  CHECK(r.outcome == Outcome::kStartCollision);
  CHECK(r.num_contacts == 0);

  // a knuckle inside: a thin plate under the knuckle of finger 0 only
  const Real xk = -g.finger_spacing / 2;
  const sgtest::Mesh k = sgtest::box_mesh(Vec3(xk - 0.002, -0.002, 0.005), Vec3(xk + 0.002, 0.002, 0.006));
  REQUIRE(g_object.build_mesh(k.view()) == Status::kOk);
  prm = RefineParams{};
  REQUIRE(close_on_mesh(g_object, g, fixed_candidate(g, Pose{}), prm, g_cull, &r, &rep) == Status::kOk);
  CHECK(r.outcome == Outcome::kStartCollision);
  CHECK(rep.start_collider == Solid::kKnuckle0);
}

TEST_CASE("refine: with thin links the refined angles are the slice model's") {
  // Where link thickness does not matter (links 0.5 mm thick) and the object is
  // the same vertices the slice model sees (spheres of 1 um around them), the
  // refined angles must be the slice model's, to the contact tolerance.
  GripperModel g = default_gripper();
  g.finger.proximal_thickness = Real(0.0005);
  g.finger.distal_thickness = Real(0.0005);
  REQUIRE(g.validate() == Status::kOk);
  const sgtest::Mesh m = sgtest::uv_sphere(Real(0.04), Vec3(0.01, -0.02, 0.03), 60, 120);
  PlanParams pp;
  pp.best_k = 10;
  REQUIRE(plan(m.points(), g, pp, g_planner, &g_plan) == Status::kOk);
  REQUIRE(g_plan.num_best >= 5);
  const RefineParams prm;
  const Real lever = Real(0.015);  // the shortest joint-to-contact distance allowed below
  for (int surface = 0; surface < 2; ++surface) {
    CAPTURE(surface);
    if (surface == 0) {
      REQUIRE(g_points.build(m.points()) == Status::kOk);
      REQUIRE(g_object.build_points(g_points, Real(1e-6)) == Status::kOk);
    } else {
      REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
    }
    int compared = 0;
    Real worst = 0, worst_back = 0;
    for (std::uint32_t i = 0; i < g_plan.num_best; ++i) {
      const GraspContacts& s = g_plan.best[i].contacts;
      GraspContacts r;
      RefineReport rep;
      REQUIRE(refine_grasp(g_object, g, s, prm, g_cull, &r, &rep) == Status::kOk);
      CAPTURE(i);
      REQUIRE(rep.start != StartPose::kRejected);
      worst_back = std::max(worst_back, rep.backoff_m);
      if (r.outcome != Outcome::kBothFingers) continue;
      ++compared;
      for (int f = 0; f < 2; ++f) {
        for (int j = 0; j < 2; ++j) {
          const Real d = std::abs(r.theta[f][j] - s.theta[f][j]);
          worst = std::max(worst, d);
          // the same vertices: the slice angle to the tolerance (a 1 um sphere
          // and the start pose's back-off of at most tol / 2 included)
          if (surface == 0) CHECK(d <= (prm.contact_tolerance * Real(1.5)) / lever);
        }
      }
    }
    // On the mesh, edges of the knuckles and links can cut into faces between
    // vertices (which the slice model cannot see): the back-off is then up to
    // about half the vertex spacing, and the angles move with it.
    MESSAGE(std::string(surface == 0 ? "vertices" : "mesh") << ", thin links: " << compared
            << " grasps, largest |refined - slice| = " << worst * 180 / 3.141592653589793
            << " deg, largest back-off " << worst_back * 1e3 << " mm");
    if (surface == 0) CHECK(worst_back <= prm.contact_tolerance);
    CHECK(compared >= 5);
  }
}

TEST_CASE("refine: point clouds close on spheres around the points") {
  const GripperModel g = default_gripper();
  const sgtest::Mesh m = sgtest::cylinder_y(Real(0.025), Real(0.06), Vec3(0, 0, 0.05), 360, 60);
  REQUIRE(g_points.build(m.points()) == Status::kOk);
  const Real radius = Real(0.0005);
  REQUIRE(g_object.build_points(g_points, radius) == Status::kOk);
  GraspContacts r;
  RefineReport rep;
  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), RefineParams{}, g_cull, &r, &rep) == Status::kOk);
  REQUIRE(r.outcome == Outcome::kBothFingers);
  for (std::size_t i = 0; i < r.num_contacts; ++i) {
    const Contact& ct = r.contacts[i];
    const Vec3 radial(ct.position.x(), 0, ct.position.z() - 0.05);
    CHECK(std::abs(radial.norm() - Real(0.025)) <= 1e-9);  // a point of the cloud
    CHECK(ct.normal.dot(radial.normalized()) > Real(0.95));  // PCA normal, outward
  }
}

TEST_CASE("refine: bad arguments and capacity are errors") {
  const GripperModel g = default_gripper();
  GraspContacts r;
  RefineReport rep;
  CollisionObject<16, 16> small;
  CHECK(refine_grasp(small, g, slice_at(Pose{}), RefineParams{}, g_cull, &r, &rep) ==
        Status::kInvalidArgument);  // not built
  const sgtest::Mesh m = sgtest::cylinder_y(Real(0.025), Real(0.06), Vec3(0, 0, 0.05), 64, 2);
  CHECK(small.build_mesh(m.view()) == Status::kCapacityExceeded);
  TriangleMesh bad = m.view();
  std::vector<std::uint32_t> idx = m.idx;
  idx[4] = 1000000;
  bad.indices = idx.data();
  CHECK(g_object.build_mesh(bad) == Status::kInvalidArgument);
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  RefineParams p;
  p.contact_tolerance = 0;
  CHECK(refine_grasp(g_object, g, slice_at(Pose{}), p, g_cull, &r, &rep) == Status::kInvalidArgument);
  CullStorage<8> tiny;
  CHECK(refine_grasp(g_object, g, slice_at(Pose{}), RefineParams{}, tiny, &r, &rep) ==
        Status::kCapacityExceeded);
  // The start pose's R must be a rotation, as find_contacts() requires: a
  // scaled, singular or mirrored R used to be closed on in a distorted frame.
  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), RefineParams{}, g_cull, &r, &rep) == Status::kOk);
  REQUIRE(close_on_mesh(g_object, g, fixed_candidate(g, Pose{}), RefineParams{}, g_cull, &r, &rep) ==
          Status::kOk);
  for (const Real k : {Real(2), Real(0.5), Real(0), Real(-1)}) {
    Pose warped;
    warped.R = k * Mat3::Identity();
    CAPTURE(k);
    CHECK(refine_grasp(g_object, g, slice_at(warped), RefineParams{}, g_cull, &r, &rep) ==
          Status::kInvalidArgument);
    CHECK(close_on_mesh(g_object, g, fixed_candidate(g, warped), RefineParams{}, g_cull, &r, &rep) ==
          Status::kInvalidArgument);
  }
  // a damaged plan result: more best grasps than PlanResult::best holds
  static PlanResult damaged;
  damaged = PlanResult{};
  damaged.num_best = static_cast<std::uint32_t>(kMaxBest + 1);
  static RefinedGrasp refined[kMaxBest + 1];
  std::size_t n = 0;
  CHECK(refine_plan(g_object, g, PlanParams{}, damaged, RefineParams{}, EncoderCalibration{}, g_planner, g_cull,
                    Span<RefinedGrasp>(refined, kMaxBest + 1), &n) == Status::kInvalidArgument);
}

TEST_CASE("refine: every sweep ends: check_refine() refuses what would not, and bisection stops at rounding") {
  const GripperModel g = default_gripper();
  const char* why = nullptr;
  CHECK(check_refine(g, RefineParams{}, &why) == Status::kOk);
  CHECK(why == nullptr);
  auto refused = [&](const GripperModel& gm, const RefineParams& p, const char* says) {
    why = nullptr;
    CHECK(check_refine(gm, p, &why) == Status::kInvalidArgument);
    REQUIRE(why != nullptr);
    CHECK_MESSAGE(std::string(why).find(says) != std::string::npos, why);
  };
  // zero-thickness links (valid for the slice model) have no body to close on a mesh
  GripperModel flat = g;
  flat.finger.distal_thickness = 0;
  REQUIRE(flat.validate() == Status::kOk);
  refused(flat, RefineParams{}, "thickness > 0");
  // steps so small that a sweep would take more than kMaxSweepSteps
  GripperModel hair = g;
  hair.finger.proximal_thickness = Real(1e-30);
  refused(hair, RefineParams{}, "kMaxSweepSteps coarse steps");
  RefineParams fine_steps;
  fine_steps.coarse_step = Real(1e-9);
  refused(g, fine_steps, "kMaxSweepSteps coarse steps");
  RefineParams far_back;
  far_back.max_backoff = Real(kMaxSweepSteps) * far_back.coarse_step * 2;
  refused(g, far_back, "max_backoff / coarse_step");
  RefineParams p;
  p.normal_k = 2;
  refused(g, p, "normal_k");
  for (const Real edge : {Real(-0.01), kMaxEdgeAngle * Real(1.001), std::numeric_limits<Real>::quiet_NaN()}) {
    RefineParams q;
    q.edge_angle = edge;
    refused(g, q, "edge_angle");
  }
  const GripperModel bad_gripper = [&] {
    GripperModel b = g;
    b.palm_width = -1;
    return b;
  }();
  refused(bad_gripper, RefineParams{}, "palm_width");
  const sgtest::Mesh m = sgtest::cylinder_y(Real(0.025), Real(0.06), Vec3(0, 0, 0.05), 360, 4);
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  GraspContacts r;
  RefineReport rep;
  CHECK(refine_grasp(g_object, flat, slice_at(Pose{}), RefineParams{}, g_cull, &r, &rep) ==
        Status::kInvalidArgument);
  // close_on_mesh() sweeps from the candidate's open angles: outside the limits they are refused
  GraspCandidate outside = fixed_candidate(g, Pose{});
  outside.theta1_open = g.finger.proximal_limits.lo - Real(0.5);
  CHECK(close_on_mesh(g_object, g, outside, RefineParams{}, g_cull, &r, &rep) == Status::kInvalidArgument);
  outside = fixed_candidate(g, Pose{});
  outside.theta2_open = g.finger.distal_limits.hi + Real(0.1);
  CHECK(close_on_mesh(g_object, g, outside, RefineParams{}, g_cull, &r, &rep) == Status::kInvalidArgument);
  // A contact tolerance far below the rounding step of the joint angles: the
  // bisection stops where no Real lies between its ends (it used to loop
  // forever), and the angle is the one the default tolerance finds, to it.
  GraspContacts ref;
  RefineReport ref_rep;
  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), RefineParams{}, g_cull, &ref, &ref_rep) == Status::kOk);
  RefineParams tiny;
  tiny.contact_tolerance = Real(1e-30);
  REQUIRE(check_refine(g, tiny) == Status::kOk);
  REQUIRE(refine_grasp(g_object, g, slice_at(Pose{}), tiny, g_cull, &r, &rep) == Status::kOk);
  const Real reach = g.finger.proximal_length + g.finger.distal_length;
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) {
      CHECK(r.stop[f][j] == ref.stop[f][j]);
      CHECK(std::abs(r.theta[f][j] - ref.theta[f][j]) <= RefineParams{}.contact_tolerance / Real(0.01));
    }
  }
  // each bisection halves a bracket of at most one coarse step: at most the
  // Real's mantissa bits per joint more than the default's
  const int mantissa = std::numeric_limits<Real>::digits;
  MESSAGE("poses tested: default tolerance " << ref_rep.steps << ", 1e-30 m " << rep.steps << " (reach "
                                             << reach << " m)");
  CHECK(rep.steps <= ref_rep.steps + 4 * (mantissa + 2));
}

namespace {

// plan() on the mesh's vertices with best_k = k, then refine_plan() of the
// best k on the mesh into out[0..k); returns how many were refined. g_object
// then refers to m's arrays.
std::size_t plan_and_refine(const GripperModel& g, const sgtest::Mesh& m, const RefineParams& prm,
                            const EncoderCalibration& cal, RefinedGrasp* out, std::size_t k) {
  PlanParams pp;
  pp.best_k = static_cast<std::uint32_t>(k);
  REQUIRE(plan(m.points(), g, pp, g_planner, &g_plan) == Status::kOk);
  REQUIRE(g_object.build_mesh(m.view()) == Status::kOk);
  std::size_t n = 0;
  REQUIRE(refine_plan(g_object, g, pp, g_plan, prm, cal, g_planner, g_cull, Span<RefinedGrasp>(out, k), &n) ==
          Status::kOk);
  return n;
}

}  // namespace

namespace {

// Checks that every contact normal of out[0..n) is a unit vector in the
// outward normal cone of the box [lo, hi] at the contact (a point within
// at_tol of a face is on it); adds the contacts to *checked and returns how
// many have a normal that is no face's (between faces: on an edge or corner).
std::size_t check_normal_cones(const RefinedGrasp* out, std::size_t n, const Vec3& lo, const Vec3& hi,
                               double at_tol, std::size_t* checked) {
  std::size_t off_face = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const GraspContacts& r = out[i].contacts;
    for (std::size_t j = 0; j < r.num_contacts; ++j) {
      const Contact& ct = r.contacts[j];
      CAPTURE(i);
      CAPTURE(static_cast<int>(ct.link));
      CAPTURE(ct.position.transpose());
      CAPTURE(ct.normal.transpose());
      CHECK(std::abs(ct.normal.norm() - 1) <= sgtest::tol(1e-9));
      for (int k = 0; k < 3; ++k) {
        const bool at_hi = std::abs(ct.position[k] - hi[k]) <= at_tol;
        const bool at_lo = std::abs(ct.position[k] - lo[k]) <= at_tol;
        if (!at_hi) CHECK(ct.normal[k] <= 1e-6);
        if (!at_lo) CHECK(ct.normal[k] >= -1e-6);
      }
      if (ct.normal.cwiseAbs().maxCoeff() < 1 - 1e-6) ++off_face;
      ++*checked;
    }
  }
  return off_face;
}

}  // namespace

TEST_CASE("refine: on boxes every contact normal lies in the box's outward normal cone") {
  // At a point of a box's surface the outward normals are the nonnegative
  // combinations of the normals of the faces the point is on: component k is
  // >= 0 on the face hi_k, <= 0 on lo_k, and 0 where the point is on neither.
  // The slicing plan of each box is refined (16 grasps): edges, corners, and
  // the palm and links lying along faces past the box's edges. So with
  // edge_angle 25 degrees, where an edge or a corner pressing on a link's
  // face takes the face's normal: the face is a supporting plane of the box
  // there, so its normal too lies in the cone.
  const GripperModel g = default_gripper();
  std::size_t off_face_without = 0;
  for (const Real edge_angle : {kMaxEdgeAngle, Real(0.436332313)}) {
    CAPTURE(edge_angle);
    RefineParams prm;
    prm.edge_angle = edge_angle;
    const Real tol = prm.contact_tolerance;
    const Vec3 boxes[][2] = {{Vec3(-0.03, -0.02, -0.04), Vec3(0.03, 0.02, 0.04)},
                             {Vec3(-0.035, -0.035, -0.035), Vec3(0.035, 0.035, 0.035)},
                             {Vec3(-0.025, -0.04, -0.015), Vec3(0.035, 0.04, 0.045)}};
    std::size_t checked = 0, off_face_all = 0;
    for (const auto& bx : boxes) {
      CAPTURE(bx[1].transpose());
      RefinedGrasp out[16];
      sgtest::Mesh m = sgtest::box_mesh(bx[0], bx[1]);  // the object's arrays
      // and a degenerate triangle (a, b, a) along each of the 12 edges, of the
      // same vertices (so the same plan): no surface, so no contact of its own
      const std::size_t corners = m.vertices();
      for (std::uint32_t a = 0; a < corners; ++a) {
        for (std::uint32_t c2 = a + 1; c2 < corners; ++c2) {
          int differ = 0;
          for (std::uint32_t k = 0; k < 3; ++k) differ += m.xyz[3 * a + k] != m.xyz[3 * c2 + k] ? 1 : 0;
          if (differ == 1) m.tri(a, c2, a);
        }
      }
      const std::size_t n = plan_and_refine(g, m, prm, EncoderCalibration{}, out, 16);
      const std::size_t off_face = check_normal_cones(out, n, bx[0], bx[1], 2 * tol, &checked);
      std::size_t fc = 0, both = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const GraspContacts& r = out[i].contacts;
        if (r.outcome == Outcome::kBothFingers && out[i].quality_valid) {
          ++both;
          fc += out[i].quality.force_closure ? 1 : 0;
        }
      }
      off_face_all += off_face;
      MESSAGE("box " << (bx[1] - bx[0]).transpose() * 1000 << " mm, edge_angle " << edge_angle << ": " << both
                     << " refined grasps on both fingers, " << fc << " force closure, " << off_face
                     << " contacts with a normal that is no face's");
    }
    CHECK(checked > 300);
    // the rule has something to do: with it, more edges give normals between faces
    if (edge_angle < kMaxEdgeAngle) CHECK(off_face_all > 2 * off_face_without);
    off_face_without = off_face_all;
  }
}

TEST_CASE("refine: on a box's cloud every contact normal lies in the box's outward normal cone; edge_angle leaves them") {
  // As above, on spheres around a 2 mm grid of a box's faces (the grid's
  // normals given: an edge's points carry one face's). A rule that gave a
  // point the normal of the one face of the solid whose plane it lies
  // beyond put 24 normals out of the cone here, at 25 degrees: where a
  // solid's end crosses the box's edge, that face is tilted along the edge.
  // So a cloud's points keep their own normals.
  const GripperModel g = default_gripper();
  const Vec3 h(0.03, 0.02, 0.04);
  static sgtest::Cloud cloud;  // g_points views its arrays
  cloud = sgtest::box_grid(h, Real(0.002));
  PlanParams pp;
  pp.best_k = 16;
  REQUIRE(plan(cloud.view(true), g, pp, g_planner, &g_plan) == Status::kOk);
  REQUIRE(g_points.build(cloud.view(true)) == Status::kOk);
  REQUIRE(g_object.build_points(g_points, Real(0.0005)) == Status::kOk);
  std::size_t off_face_without = 0;
  for (const Real edge_angle : {kMaxEdgeAngle, Real(0.436332313)}) {
    CAPTURE(edge_angle);
    RefineParams prm;
    prm.edge_angle = edge_angle;
    RefinedGrasp out[16];
    std::size_t n = 0;
    REQUIRE(refine_plan(g_object, g, pp, g_plan, prm, EncoderCalibration{}, g_planner, g_cull,
                        Span<RefinedGrasp>(out, 16), &n) == Status::kOk);
    std::size_t checked = 0;
    const std::size_t off_face = check_normal_cones(out, n, -h, h, sgtest::tol(1e-9, 0.1), &checked);
    MESSAGE("edge_angle " << edge_angle << ": " << n << " refined, " << checked << " contacts, " << off_face
                          << " with a normal that is no face's");
    CHECK(checked > 50);
    if (edge_angle < kMaxEdgeAngle) CHECK(off_face == off_face_without);
    off_face_without = off_face;
  }
}

TEST_CASE("refine: refine_plan refines the best grasps, re-evaluates quality and gives the tendon command") {
  const GripperModel g = default_gripper();
  EncoderCalibration cal;
  cal.zero_raw[0] = 100;
  RefinedGrasp out[5];
  const sgtest::Mesh m = sgtest::cylinder_y(Real(0.03), Real(0.1), Vec3::Zero(), 128, 60);  // the object's arrays
  const std::size_t n = plan_and_refine(g, m, RefineParams{}, cal, out, 5);
  PlanParams pp;
  pp.best_k = 5;
  REQUIRE(n == std::min<std::size_t>(5, g_plan.num_best));
  int usable = 0;
  for (std::size_t i = 0; i < n; ++i) {
    CAPTURE(i);
    const RefinedGrasp& r = out[i];
    if (r.contacts.outcome != Outcome::kBothFingers) continue;
    ++usable;
    REQUIRE(r.quality_valid);
    // a cylinder wrapped by both fingers stays a force-closure grasp
    CHECK(r.quality.force_closure);
    CHECK(r.quality.epsilon_exact);
    REQUIRE(r.tendon_valid);
    for (int f = 0; f < 2; ++f) {
      const Real x = g.tendon.proximal_pulley_radius * (r.contacts.theta[f][0] - g.finger.open_proximal) +
                     g.tendon.distal_pulley_radius * (r.contacts.theta[f][1] - g.finger.open_distal);
      CHECK(r.tendon.displacement_m[f] == doctest::Approx(x).epsilon(1e-12));
      CHECK(r.tendon.displacement_m[f] > 0);  // closing
    }
    for (int f = 0; f < 2; ++f)
      for (int j = 0; j < 2; ++j)
        CHECK(r.report.delta_theta[f][j] == doctest::Approx(r.contacts.theta[f][j] - g_plan.best[i].contacts.theta[f][j]));
  }
  CHECK(usable >= 1);
  std::size_t none = 7;
  CHECK(refine_plan(g_object, g, pp, g_plan, RefineParams{}, cal, g_planner, g_cull, Span<RefinedGrasp>(), &none) ==
        Status::kOk);
  CHECK(none == 0);
}
