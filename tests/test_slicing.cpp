// test_slicing.cpp — the slicing contact search against closed forms and brute force.
#include <doctest/doctest.h>

#include <limits>
#include <memory>

#include "slicegrasp/slicing.hpp"
#include "support/precision.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"
#include "support/slicing_ref.hpp"

using namespace slicegrasp;
using sgtest::Cloud;
using sgtest::kPi;

namespace {

using Tree = Octree<60000, 30000>;

struct Run {
  std::unique_ptr<Tree> tree = std::make_unique<Tree>();
  GraspContacts res;
};

// Runs one candidate whose start pose is `pose`, on `c` given in the gripper's start frame
// (the cloud is moved to the object frame by `pose`).
void run(Run& r, Cloud c, const Pose& pose, bool fixed, Real max_adv, bool normals = true,
         const SliceParams& prm = {}) {
  c.transform(pose.R, pose.t);
  static Cloud keep;  // the tree views the points: keep them alive
  keep = std::move(c);
  REQUIRE(r.tree->build(keep.view(normals)) == Status::kOk);
  const GripperModel g = default_gripper();
  GraspCandidate cand;
  cand.start = pose;
  cand.theta1_open = g.finger.open_proximal;
  cand.theta2_open = g.finger.open_distal;
  cand.fixed_standoff = fixed;
  cand.max_advance = max_adv;
  REQUIRE(find_contacts(*r.tree, g, cand, prm, &r.res) == Status::kOk);
}

Real deg(Real d) { return d * kPi / 180; }

// The default pool of gripper g for cloud c.
std::vector<GraspCandidate> default_pool(const Cloud& c, const GripperModel& g) {
  ObjectFrame f;
  REQUIRE(analyse_object(c.view(), g, ClassifierParams{}, &f) == Status::kOk);
  std::vector<GraspCandidate> pool(1000);
  std::size_t n = 0;
  REQUIRE(generate_pool(f, g, PoolParams{}, Span<GraspCandidate>(pool.data(), pool.size()), &n) == Status::kOk);
  pool.resize(n);
  return pool;
}

// find_contacts_for_pool over the whole pool into res (resized to it).
PoolSummary contacts_for(const Tree& tree, const GripperModel& g, const std::vector<GraspCandidate>& pool,
                         std::vector<GraspContacts>& res) {
  res.resize(pool.size());
  PoolSummary sum;
  REQUIRE(find_contacts_for_pool(tree, g, Span<const GraspCandidate>(pool.data(), pool.size()), SliceParams{},
                                 Span<GraspContacts>(res.data(), res.size()), &sum) == Status::kOk);
  return sum;
}

// Rings of a cylinder whose axis is the gripper's y axis, centred at (x, z) = (0, zc).
Cloud circle_rings(Real radius, Real zc, Real spacing) {
  Cloud c;
  const int n = static_cast<int>(2 * kPi * radius / spacing);
  for (Real y = -0.012; y <= 0.0120001; y += 0.002) {
    for (int i = 0; i < n; ++i) {
      const Real a = 2 * kPi * i / n;
      c.add(Vec3(radius * std::sin(a), y, zc + radius * std::cos(a)), Vec3(std::sin(a), 0, std::cos(a)));
    }
  }
  return c;
}

// Angle (our convention: from +z toward +x) of the tangent from p to the circle (c, R)
// on the closing side, and the tangent length.
Real tangent_angle(const Vec2& p, const Vec2& c, Real R, Real* length) {
  const Vec2 d = c - p;
  *length = std::sqrt(d.squaredNorm() - R * R);
  return std::atan2(d.x(), d.y()) - std::asin(R / d.norm());
}

}  // namespace

TEST_CASE("slicing: closing on a cylinder equals the closed-form tangent angles") {
  const GripperModel g = default_gripper();
  const Real R = 0.025, zc = 0.060;
  sgtest::Rng rng(sgtest::g_seed);
  for (int trial = 0; trial < 3; ++trial) {
    Pose pose;  // identity first, then random poses: the answer must not depend on the frame
    if (trial > 0) {
      pose.R = sgtest::random_rotation(rng);
      pose.t = rng.in_box(Vec3::Constant(-1), Vec3::Constant(1));
    }
    Run r;
    run(r, circle_rings(R, zc, 0.0001), pose, true, 0);
    const GraspContacts& res = r.res;
    REQUIRE(res.outcome == Outcome::kBothFingers);
    const FingerPoints open = finger_points(g, 0, 0, 0);
    Real len1 = 0, len2 = 0;
    const Real t1 = tangent_angle(open.proximal_joint, Vec2(0, zc), R, &len1);
    REQUIRE(len1 <= g.finger.proximal_length);  // the proximal link touches
    const FingerPoints after = finger_points(g, 0, t1, 0);
    const Real t2 = tangent_angle(after.distal_joint, Vec2(0, zc), R, &len2) - t1;
    REQUIRE(len2 <= g.finger.distal_length);
    REQUIRE(t2 <= g.finger.distal_limits.hi);
    MESSAGE("closed form: theta1 = " << t1 * 180 / kPi << " deg, theta2 = " << t2 * 180 / kPi << " deg");
    for (int f = 0; f < 2; ++f) {
      CHECK(std::abs(res.theta[f][0] - t1) < 1e-4);
      CHECK(std::abs(res.theta[f][1] - t2) < 1e-4);
      CHECK(res.stop[f][0] == JointStop::kTouched);
      CHECK(res.stop[f][1] == JointStop::kTouched);
    }
    CHECK(res.advance == 0);
    CHECK_FALSE(res.palm_contact);
    CHECK(res.type == GraspType::kEnveloping);
    // Every contact is a true surface point near a link, with the given outward normal.
    for (std::size_t k = 0; k < res.num_contacts; ++k) {
      const Contact& ct = res.contacts[k];
      const Vec3 q = pose.to_gripper(ct.position);
      CHECK(std::abs(std::hypot(q.x(), q.z() - zc) - R) < sgtest::tol(1e-9, 0.1));  // m
      CHECK((pose.R.transpose() * ct.normal - Vec3(q.x(), 0, q.z() - zc) / R).norm() < sgtest::tol(1e-9));
      CHECK(ct.link != Link::kPalm);
    }
  }
}

TEST_CASE("slicing: a box is approached until the palm touches, then the fingers close") {
  const GripperModel g = default_gripper();
  // Box x in [-25, 25] mm, y in [-15, 15] (wider than the palm), z in [z0, z0 + 60], as a 0.5 mm grid of its faces.
  const Real z0 = 0.100;
  const Cloud box = sgtest::box_grid(Vec3(0.025, 0.015, 0.030), 0.0005, Vec3(0, 0, z0 + 0.030));
  Run r;
  run(r, box, Pose{}, false, 0.5);
  const GraspContacts& res = r.res;
  // The palm face (not the knuckles at |x| >= 27 mm, nor the open fingers) meets the bottom face.
  CHECK(res.advance == doctest::Approx(z0).epsilon(sgtest::tol(1e-12)));
  CHECK(res.palm_contact);
  // The proximal link (joint at (-35, 20) mm) first meets the top corner (-25, 60): atan2(10, 40),
  // before the straight fingers' tips would meet at the mid-plane (asin(35 / 90) = 22.9 deg).
  const Real t1 = std::atan2(0.010, 0.040);
  // Then the distal link turns about J2 until its tip reaches the mid-plane, where the other
  // finger is (it would need 88 deg to reach the top face): asin(-J2x / Ld) - theta1.
  const Real j2x = -0.035 + 0.050 * std::sin(t1);
  const Real t2 = std::asin(-j2x / 0.040) - t1;
  for (int f = 0; f < 2; ++f) {
    CHECK(std::abs(res.theta[f][0] - t1) < sgtest::tol(1e-9));
    CHECK(res.stop[f][0] == JointStop::kTouched);
    CHECK(std::abs(res.theta[f][1] - t2) < sgtest::tol(1e-9));
    CHECK(res.stop[f][1] == JointStop::kMetOtherFinger);
  }
  CHECK(res.type == GraspType::kEnveloping);
  std::size_t palm = 0, prox = 0, dist = 0;
  for (std::size_t k = 0; k < res.num_contacts; ++k) {
    const Contact& ct = res.contacts[k];
    const Vec3 q = ct.position - Vec3(0, 0, res.advance);
    if (ct.link == Link::kPalm) {
      ++palm;
      CHECK(std::abs(q.z()) < 1e-12);
    } else if (ct.link == Link::kProximal0 || ct.link == Link::kProximal1) {
      ++prox;
      CHECK(std::abs(std::abs(q.x()) - 0.025) < 0.001);
      // Within the 0.5 mm tolerance of a link crossing the side face at t1 from vertical.
      CHECK(q.z() <= 0.060 + sgtest::tol(1e-12, 0.1));  // m
      CHECK(0.060 - q.z() <= 0.0005 / std::sin(t1) + 1e-9);
      CHECK(std::abs(q.y()) <= g.finger.link_width / 2);
    } else {
      ++dist;
    }
  }
  // The bottom patch under the palm is represented by its four corners: x = +-25 mm, y = +-12 mm.
  CHECK(palm == 4);
  Real xmin = 1, xmax = -1, ymin = 1, ymax = -1;
  for (std::size_t k = 0; k < res.num_contacts; ++k) {
    if (res.contacts[k].link != Link::kPalm) continue;
    xmin = std::min(xmin, res.contacts[k].position.x());
    xmax = std::max(xmax, res.contacts[k].position.x());
    ymin = std::min(ymin, res.contacts[k].position.y());
    ymax = std::max(ymax, res.contacts[k].position.y());
  }
  CHECK(xmin == doctest::Approx(-0.025));
  CHECK(xmax == doctest::Approx(0.025));
  CHECK(ymin >= -g.palm_depth / 2 - 1e-12);
  CHECK(ymin < -g.palm_depth / 2 + 0.0006);
  CHECK(ymax > g.palm_depth / 2 - 0.0006);
  CHECK(prox >= 2);
  CHECK(dist == 0);
  CHECK(res.num_contacts <= kMaxContactsPerGrasp);
}

TEST_CASE("slicing: with edge_angle, a box's edge presses along the link's normal") {
  // The scene of the test above: each proximal link leans t1 = atan2(10, 40)
  // = 14.04 degrees inward and rests on the box's top edge, x = -+25 mm,
  // z = 60 mm, 10 mm below its end. The points it touches lie on the side
  // face (normal -+x, 14.04 degrees from the link's) and on the top face
  // (normal +z, 75.96 degrees from it), and both faces' planes cut the link.
  // Physically the edge pushes on the link along the link's own normal:
  // (-+cos t1, 0, sin t1) out of the object. The palm lies on the bottom face
  // and across its edges.
  const Real z0 = 0.100;
  const Cloud box = sgtest::box_grid(Vec3(0.025, 0.015, 0.030), 0.0005, Vec3(0, 0, z0 + 0.030));
  const Real t1 = std::atan2(0.010, 0.040);
  Run off;
  run(off, box, Pose{}, false, 0.5);
  for (const Real edge_deg : {Real(10), Real(20), Real(90)}) {
    CAPTURE(edge_deg);
    SliceParams prm;
    prm.edge_angle = edge_deg == 90 ? kMaxEdgeAngle : deg(edge_deg);
    Run r;
    run(r, box, Pose{}, false, 0.5, true, prm);
    // The normals do not move the gripper: the same pose, joints and contact points.
    CHECK(r.res.advance == off.res.advance);
    REQUIRE(r.res.num_contacts == off.res.num_contacts);
    std::size_t side = 0, top = 0, palm = 0;
    for (std::size_t k = 0; k < r.res.num_contacts; ++k) {
      const Contact& ct = r.res.contacts[k];
      CHECK(ct.point == off.res.contacts[k].point);
      const Vec3 given = r.tree->points().normal(ct.point);
      // without edge_angle every contact keeps its point's normal
      CHECK((off.res.contacts[k].normal - given).norm() == 0);
      CAPTURE(ct.position.transpose());
      if (ct.link == Link::kPalm) {
        // The patch's corners lie on the bottom edges x = -+25 mm, whose grid
        // points carry the side face's normal: 90 degrees from the palm's.
        ++palm;
        const bool bottom = given.z() < Real(-0.5);
        CHECK((ct.normal - (bottom || edge_deg == 90 ? given : Vec3(0, 0, -1))).norm() == 0);
        continue;
      }
      REQUIRE((ct.link == Link::kProximal0 || ct.link == Link::kProximal1));
      const Real sx = ct.link == Link::kProximal0 ? Real(-1) : Real(1);
      const Vec3 link_normal(sx * std::cos(t1), 0, std::sin(t1));
      const bool on_top = given.z() > Real(0.5);
      (on_top ? top : side) += 1;
      const Real departs = on_top ? kPi / 2 - t1 : t1;  // from the link's normal
      const bool takes_link = edge_deg < 90 && departs > deg(edge_deg);
      CHECK((ct.normal - (takes_link ? link_normal : given)).norm() < sgtest::tol(1e-9));
    }
    CHECK(palm == 4);
    CHECK(side >= 2);  // both links touch side points; the top ones depend on the grid
  }
}

TEST_CASE("slicing: with edge_angle, a link's end on a face keeps the face's normal") {
  // A block x in [-20, -10] mm, z in [60, 130] mm, in front of finger 0
  // (proximal joint at (-35, 20) mm; links 50 + 40 mm). The straight finger
  // closes until its tip, 90 mm from the joint, reaches the face x = -20:
  // asin(15 / 90) = 9.59 degrees, at z = 108.7 mm. The face's normal (-x)
  // departs 9.59 degrees from the distal link's, more than the 5 degree
  // edge_angle, but its plane has the whole link on its outer side: the link
  // rests its end on the face, whose normal stands.
  const Cloud block = sgtest::box_grid(Vec3(0.005, 0.015, 0.035), 0.0005, Vec3(-0.015, 0, 0.095));
  for (const Real edge_deg : {Real(5), Real(90)}) {
    CAPTURE(edge_deg);
    SliceParams prm;
    prm.edge_angle = edge_deg == 90 ? kMaxEdgeAngle : deg(edge_deg);
    Run r;
    run(r, block, Pose{}, true, 0, true, prm);
    CHECK(std::abs(r.res.theta[0][0] - std::asin(Real(15) / 90)) < deg(Real(0.05)));
    std::size_t tip = 0;
    for (std::size_t k = 0; k < r.res.num_contacts; ++k) {
      const Contact& ct = r.res.contacts[k];
      CAPTURE(ct.position.transpose());
      REQUIRE(ct.link == Link::kDistal0);
      CHECK(ct.along > Real(0.0395));  // the link's end
      CHECK(std::abs(ct.position.x() + 0.020) < sgtest::tol(1e-9, 0.1));
      CHECK((ct.normal - Vec3(-1, 0, 0)).norm() == 0);
      ++tip;
    }
    CHECK(tip >= 2);  // the face across the link's width
  }
}

TEST_CASE("slicing: with edge_angle, an edge across the palm's depth and a face on a knuckle top's edge") {
  SliceParams on;
  on.edge_angle = deg(25);
  {
    // A roof: two 30 x 10 mm faces meeting in an edge along x at y = 0,
    // z = 50 mm, rising at 45 degrees to either side, with normals
    // (0, -+0.707, -0.707), 45 degrees from the palm's. Their planes cut the
    // palm's face across its depth (y), not along x: with the rule the
    // palm's contacts on the edge take (0, 0, -1).
    Cloud box;
    const Real h = std::sqrt(Real(0.5));
    for (const Real side : {Real(-1), Real(1)}) {
      for (int i = 0; i <= 60; ++i) {
        for (int j = 0; j <= 20; ++j) {
          const Real x = Real(-0.015) + Real(0.0005) * static_cast<Real>(i), t = Real(0.0005) * static_cast<Real>(j);
          box.add(Vec3(x, side * t * h, Real(0.05) + t * h), Vec3(0, side * h, -h));
        }
      }
    }
    for (const bool rule : {true, false}) {
      CAPTURE(rule);
      Run r;
      run(r, box, Pose{}, false, 0.5, true, rule ? on : SliceParams{});
      CHECK(std::abs(r.res.advance - 0.05) < sgtest::tol(1e-9, 0.1));
      std::size_t palm = 0;
      for (std::size_t k = 0; k < r.res.num_contacts; ++k) {
        const Contact& ct = r.res.contacts[k];
        if (ct.link != Link::kPalm) continue;
        ++palm;
        CAPTURE(ct.position.transpose());
        const Vec3 given = r.tree->points().normal(ct.point);
        CHECK(std::abs(std::abs(given.y()) - h) < sgtest::tol(1e-9));
        CHECK((ct.normal - (rule ? Vec3(0, 0, -1) : given)).norm() == 0);
      }
      CHECK(palm >= 2);  // the edge's two ends
    }
  }
  {
    // An 8 mm slab turned 30 degrees about y: its bottom face, normal
    // (-0.5, 0, -0.866), descends toward +x and rests on the inner edge
    // (x = -27 mm) of finger 0's knuckle top (x in [-43, -27] mm, 20 mm
    // above the palm), reached after a 50 mm advance. The face's plane cuts
    // nothing of the knuckle top (the knuckle lies below it on the -x side),
    // so the face's normal stands, 30 degrees from the palm's; measured
    // against the palm's 100 mm face it would have cut 38 mm.
    const Real hz = 0.004, s30 = std::sin(deg(30)), c30 = std::cos(deg(30));
    Cloud slab = sgtest::box_grid(Vec3(0.008, 0.015, hz), 0.0005);
    slab.transform(Mat3(Eigen::AngleAxis<Real>(deg(30), Vec3::UnitY()).toRotationMatrix()), Vec3(Real(-0.027) + hz * s30, 0, Real(0.07) + hz * c30));
    Run r;
    run(r, slab, Pose{}, false, 0.5, true, on);
    CHECK(std::abs(r.res.advance - 0.05) < 1e-3);
    std::size_t knuckle = 0;
    for (std::size_t k = 0; k < r.res.num_contacts; ++k) {
      const Contact& ct = r.res.contacts[k];
      if (ct.link != Link::kPalm) continue;
      ++knuckle;
      CAPTURE(ct.position.transpose());
      CHECK(std::abs(ct.along + 0.027) < 0.0006);                        // on the knuckle top's edge
      CHECK(std::abs(ct.position.z() - r.res.advance - 0.020) < 0.0006);  // 20 mm above the palm
      const Vec3 given = r.tree->points().normal(ct.point);
      CHECK((given - Vec3(-s30, 0, -c30)).norm() < sgtest::tol(1e-9));
      CHECK((ct.normal - given).norm() == 0);
    }
    CHECK(knuckle >= 2);  // across the knuckle's width
  }
}

TEST_CASE("slicing: first-touch angles equal brute-force stepping on random points") {
  const GripperModel g = default_gripper();
  sgtest::Rng rng(sgtest::g_seed + 7);
  // Step (rad) and hit distance (m): the tip moves 90 mm * dth = 0.45 um < eps per step, so no
  // point is stepped over; a hit is seen up to eps / r early (r >= 10 mm here: points lie at
  // z >= 30 mm, joint at 20 mm).
  const Real dth = 5e-6, eps = 1e-6;
  const Real tol1 = 2 * dth + eps / 0.010;
  auto seg_d = [](const Vec2& a, const Vec2& b, const Vec2& p) {
    const Vec2 d = b - a;
    const Real t = std::clamp((p - a).dot(d) / d.squaredNorm(), Real(0), Real(1));
    return (a + t * d - p).norm();
  };
  int compared = 0;
  // Clouds that start in collision are drawn again, until 8 are compared (12
  // draws fell short at SLICEGRASP_SEED=3).
  for (int trial = 0; trial < 200 && compared < 8; ++trial) {
    Cloud c;
    for (int i = 0; i < 12; ++i) c.add(rng.in_box(Vec3(-0.03, -0.005, 0.03), Vec3(0.05, 0.005, 0.12)));
    Run r;
    run(r, c, Pose{}, true, 0, false);
    if (r.res.outcome == Outcome::kStartCollision) continue;
    // Finger 0 in (x, z): step theta1, then theta2.
    Real th1 = g.finger.open_proximal, th2 = g.finger.open_distal;
    auto hit = [&](Real a1, Real a2, bool distal_only) {
      const FingerPoints p = finger_points(g, 0, a1, a2);
      for (std::size_t i = 0; i < c.size(); ++i) {
        const Vec2 q(c.point(i).x(), c.point(i).z());
        if (!distal_only && seg_d(p.proximal_joint, p.distal_joint, q) < eps) return true;
        if (seg_d(p.distal_joint, p.tip, q) < eps) return true;
      }
      return false;
    };
    auto past_mid = [&](Real a1, Real a2) {  // the other finger is met at x = 0
      const FingerPoints p = finger_points(g, 0, a1, a2);
      return p.distal_joint.x() >= 0 || p.tip.x() >= 0;
    };
    while (th1 < g.finger.proximal_limits.hi && !hit(th1, th2, false) && !past_mid(th1, th2)) th1 += dth;
    th1 = std::min(th1, g.finger.proximal_limits.hi);
    while (th2 < g.finger.distal_limits.hi && !hit(th1, th2, true) && !past_mid(th1, th2)) th2 += dth;
    th2 = std::min(th2, g.finger.distal_limits.hi);
    CAPTURE(trial);
    CHECK(std::abs(r.res.theta[0][0] - th1) < tol1);
    CHECK(std::abs(r.res.theta[0][1] - th2) < 4 * tol1);  // carries theta1's error on a lever
    ++compared;
  }
  CHECK(compared >= 8);
}

TEST_CASE("is_rotation: proper rotations to within 1e-4, nothing else") {
  sgtest::Rng rng(sgtest::g_seed + 41);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = Eigen::AngleAxis<Real>(rng.uniform(-kPi, kPi), rng.unit()).toRotationMatrix();
    CAPTURE(i);
    CHECK(is_rotation(R));
    CHECK_FALSE(is_rotation(-R));                 // det -1: a rotation times a point mirror
    CHECK_FALSE(is_rotation(Real(1.01) * R));     // R^T R = 1.0201 I
    Mat3 near = R;
    near(i % 3, (i / 3) % 3) += Real(1e-6);       // within rounding of a rotation
    CHECK(is_rotation(near));
    Mat3 off = R;
    off(i % 3, (i / 3) % 3) += Real(1e-2);        // |R^T R - I| of about 1e-2
    CHECK_FALSE(is_rotation(off));
  }
  Mat3 cyc;  // the cyclic permutation x -> y -> z -> x: a rotation by 120 degrees
  cyc << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  CHECK(is_rotation(cyc));
  Mat3 swap;  // x <-> y: a mirror, orthogonal but det -1
  swap << 0, 1, 0, 1, 0, 0, 0, 0, 1;
  CHECK_FALSE(is_rotation(swap));
  CHECK_FALSE(is_rotation(Mat3::Zero()));
  Mat3 nan = Mat3::Identity();
  nan(1, 2) = std::numeric_limits<Real>::quiet_NaN();
  CHECK_FALSE(is_rotation(nan));
  Mat3 inf = Mat3::Identity();
  inf(0, 0) = std::numeric_limits<Real>::infinity();
  CHECK_FALSE(is_rotation(inf));
}

TEST_CASE("slicing: outcomes, stop reasons and errors") {
  const GripperModel g = default_gripper();
  SUBCASE("nothing in the slab") {
    Cloud c;
    for (int i = 0; i < 100; ++i) c.add(Vec3(0, 0.5 + 0.001 * i, 0.05));  // far off the finger plane
    Run r;
    run(r, c, Pose{}, false, 0.2);
    CHECK(r.res.outcome == Outcome::kEmptySlice);
  }
  SUBCASE("a small object out of every link's reach: the fingers close until they meet") {
    // Around (0, 106) mm: 92 mm from the proximal joint (reach 90), 87 mm from the distal
    // joint of a fully closed proximal link (reach 40); inside the slice's clip box.
    Cloud c;
    for (int i = 0; i < 50; ++i) c.add(Vec3(0.0005 * (i % 5), 0.0005 * (i / 5) - 0.002, 0.105 + 0.0002 * (i % 7)));
    Run r;
    run(r, c, Pose{}, true, 0);
    CHECK(r.res.points_tested < 50);  // out of reach: the searches prune nearly every point
    CHECK(r.res.outcome == Outcome::kNoFingerContact);
    for (int f = 0; f < 2; ++f) {
      // The straight finger's tip (90 mm from a joint 35 mm off the mid-plane) meets the
      // other finger at asin(35 / 90); the distal joint is then already at the mid-plane.
      CHECK(r.res.stop[f][0] == JointStop::kMetOtherFinger);
      CHECK(r.res.theta[f][0] == doctest::Approx(std::asin(35.0 / 90.0)));
      CHECK(r.res.stop[f][1] == JointStop::kMetOtherFinger);
      CHECK(r.res.theta[f][1] == doctest::Approx(0).epsilon(1e-12));
    }
  }
  SUBCASE("an empty slice closes the fingers the same way") {
    Cloud c;
    for (int i = 0; i < 100; ++i) c.add(Vec3(0, 0.5 + 0.001 * i, 0.05));
    Run r;
    run(r, c, Pose{}, false, 0.2);
    CHECK(r.res.outcome == Outcome::kEmptySlice);
    CHECK(r.res.stop[0][0] == JointStop::kMetOtherFinger);
    CHECK(r.res.theta[1][0] == doctest::Approx(std::asin(35.0 / 90.0)));
  }
  SUBCASE("an object through the palm at the start is a start collision") {
    const Cloud c = sgtest::box_grid(Vec3(0.02, 0.02, 0.02), 0.002, Vec3(0, 0, 0.01));
    Run r;
    run(r, c, Pose{}, true, 0);
    CHECK(r.res.outcome == Outcome::kStartCollision);
  }
  SUBCASE("a point resting on the open finger blocks the proximal joint") {
    // A point on the open proximal link of finger 0 (theta1 = -20 deg), 30 mm from the joint.
    const FingerPoints p = finger_points(g, 0, g.finger.open_proximal, 0);
    const Vec2 q = p.proximal_joint + 0.6 * (p.distal_joint - p.proximal_joint);
    Cloud c;
    c.add(Vec3(q.x(), 0, q.y()));
    c.add(Vec3(0.2, 0, 0.3));  // far away, keeps the cloud non-degenerate
    Run r;
    run(r, c, Pose{}, true, 0);
    CHECK(r.res.stop[0][0] == JointStop::kBlocked);
    CHECK(r.res.theta[0][0] == doctest::Approx(g.finger.open_proximal));
    bool on_proximal0 = false;
    for (std::size_t k = 0; k < r.res.num_contacts; ++k) on_proximal0 |= r.res.contacts[k].link == Link::kProximal0;
    CHECK(on_proximal0);
  }
  SUBCASE("bad parameters and candidates are invalid arguments") {
    const Cloud c = circle_rings(0.025, 0.06, 0.0005);
    auto tree = std::make_unique<Tree>();
    GraspCandidate cand;
    cand.theta1_open = g.finger.open_proximal;
    cand.fixed_standoff = true;
    GraspContacts out;
    CHECK(find_contacts(*tree, g, cand, SliceParams{}, &out) == Status::kEmptyInput);
    REQUIRE(tree->build(c.view()) == Status::kOk);
    CHECK(find_contacts(*tree, g, cand, SliceParams{}, nullptr) == Status::kInvalidArgument);
    SliceParams bad;
    bad.contact_tolerance = 0;
    CHECK(find_contacts(*tree, g, cand, bad, &out) == Status::kInvalidArgument);
    bad = SliceParams{};
    bad.patch_tolerance = 2 * bad.contact_tolerance;
    CHECK(find_contacts(*tree, g, cand, bad, &out) == Status::kInvalidArgument);
    for (const Real edge : {Real(-0.01), kMaxEdgeAngle * Real(1.001), std::numeric_limits<Real>::quiet_NaN()}) {
      SliceParams bad_edge;
      bad_edge.edge_angle = edge;
      CHECK(find_contacts(*tree, g, cand, bad_edge, &out) == Status::kInvalidArgument);
    }
    GraspCandidate nan_pose = cand;
    nan_pose.start.t.x() = std::numeric_limits<Real>::quiet_NaN();
    CHECK(find_contacts(*tree, g, nan_pose, SliceParams{}, &out) == Status::kInvalidArgument);
    // R must be a rotation: scaled, singular or mirrored ones are refused
    for (const Real k : {Real(2), Real(0), Real(-1)}) {
      GraspCandidate warped = cand;
      warped.start.R = k * Mat3::Identity();
      CHECK(find_contacts(*tree, g, warped, SliceParams{}, &out) == Status::kInvalidArgument);
    }
    GraspCandidate inf_adv = cand;
    inf_adv.max_advance = std::numeric_limits<Real>::infinity();
    CHECK(find_contacts(*tree, g, inf_adv, SliceParams{}, &out) == Status::kInvalidArgument);
    // Open angles outside the joint limits (the joints close from them toward
    // their upper limits) or not numbers.
    for (const Real th1 : {g.finger.proximal_limits.hi + Real(0.3), g.finger.proximal_limits.lo - Real(0.01),
                           std::numeric_limits<Real>::quiet_NaN()}) {
      GraspCandidate open = cand;
      open.theta1_open = th1;
      CHECK(find_contacts(*tree, g, open, SliceParams{}, &out) == Status::kInvalidArgument);
    }
    for (const Real th2 : {g.finger.distal_limits.hi + Real(0.01), g.finger.distal_limits.lo - Real(0.3),
                           std::numeric_limits<Real>::infinity()}) {
      GraspCandidate open = cand;
      open.theta2_open = th2;
      CHECK(find_contacts(*tree, g, open, SliceParams{}, &out) == Status::kInvalidArgument);
    }
    GraspCandidate at_limits = cand;  // the limits themselves are allowed
    at_limits.theta1_open = g.finger.proximal_limits.hi;
    at_limits.theta2_open = g.finger.distal_limits.lo;
    CHECK(find_contacts(*tree, g, at_limits, SliceParams{}, &out) == Status::kOk);
    // the caller's normals are passed to the wrenches: NaN or zero ones at a contact are refused
    // (they used to come back as kOk with NaN contact normals)
    CHECK(find_contacts(*tree, g, cand, SliceParams{}, &out) == Status::kOk);
    REQUIRE(out.num_contacts > 0);
    for (int bad_kind = 0; bad_kind < 2; ++bad_kind) {
      Cloud broken = c;
      for (Real& v : broken.nrm) v = bad_kind == 0 ? std::numeric_limits<Real>::quiet_NaN() : Real(0);
      auto t2 = std::make_unique<Tree>();
      REQUIRE(t2->build(broken.view(true)) == Status::kOk);
      CHECK(find_contacts(*t2, g, cand, SliceParams{}, &out) == Status::kInvalidArgument);
    }
  }
}

TEST_CASE("slicing: without normals, contact normals are estimated and face the link") {
  const Real R = 0.025, zc = 0.060;
  Run r;
  run(r, circle_rings(R, zc, 0.0005), Pose{}, true, 0, false);
  REQUIRE(r.res.outcome == Outcome::kBothFingers);
  REQUIRE(r.res.num_contacts > 0);
  for (std::size_t k = 0; k < r.res.num_contacts; ++k) {
    const Contact& ct = r.res.contacts[k];
    const Vec3 truth = Vec3(ct.position.x(), 0, ct.position.z() - zc) / R;
    CHECK(ct.normal.dot(truth) > std::cos(deg(3)));
  }
}

TEST_CASE("slicing: a whole pool on a cylinder; symmetric candidates close both fingers alike") {
  sgtest::Rng rng(sgtest::g_seed + 9);
  const Cloud c = sgtest::cylinder_surface(rng, 10000, Real(0.03), Real(0.2));
  auto tree = std::make_unique<Tree>();
  REQUIRE(tree->build(c.view(true)) == Status::kOk);
  const GripperModel g = default_gripper();
  const std::vector<GraspCandidate> pool = default_pool(c, g);
  const std::size_t n = pool.size();
  std::vector<GraspContacts> res;
  PoolSummary sum = contacts_for(*tree, g, pool, res);
  CHECK(sum.candidates == n);
  CHECK(sum.both_fingers + sum.one_finger + sum.no_finger_contact + sum.empty_slice + sum.start_collision +
            sum.fingers_collide == n);
  // A 60 mm cylinder across the finger plane is wrapped: palm on the side, both fingers around.
  // Cross-section is a circle: the closed forms of the first test apply to each candidate.
  std::size_t checked = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (res[i].outcome != Outcome::kBothFingers) continue;
    // Random surface samples are ~2 mm apart: tangent contacts differ by up to ~2 mm / 50 mm.
    CHECK(std::abs(res[i].theta[0][0] - res[i].theta[1][0]) < 0.1);
    ++checked;
  }
  CHECK(checked >= n / 2);
  std::vector<GraspContacts> too_few(n - 1);
  CHECK(find_contacts_for_pool(*tree, g, Span<const GraspCandidate>(pool.data(), n), SliceParams{},
                               Span<GraspContacts>(too_few.data(), too_few.size()), &sum) == Status::kCapacityExceeded);
}

namespace {

// find_contacts on `tree` (built on `cloud`, normals given) gives
// sgtest::slicing_reference's answer for candidate c: the outcome, the advance,
// each joint's angle and stop reason, and every link's contact points.
// Returns find_contacts' result.
GraspContacts expect_reference(const OctreeBase& tree, const Cloud& cloud, const GripperModel& g,
                               const GraspCandidate& c, const SliceParams& sp) {
  GraspContacts got;
  REQUIRE(find_contacts(tree, g, c, sp, &got) == Status::kOk);
  const sgtest::RefResult want = sgtest::slicing_reference(cloud.view(true), g, c, sp);
  REQUIRE(got.outcome == want.outcome);
  if (want.outcome == Outcome::kStartCollision) return got;
  CHECK(got.advance == doctest::Approx(want.advance).epsilon(sgtest::tol(1e-12)));
  for (int fi = 0; fi < 2; ++fi) {
    for (int j = 0; j < 2; ++j) {
      CHECK(got.stop[fi][j] == want.stop[fi][j]);
      CHECK(std::abs(got.theta[fi][j] - want.theta[fi][j]) < sgtest::tol_grazing(1e-9));
    }
  }
  if (want.outcome == Outcome::kEmptySlice) return got;
  std::vector<std::uint32_t> links[5];
  for (std::size_t k = 0; k < got.num_contacts; ++k) {
    links[static_cast<int>(got.contacts[k].link)].push_back(got.contacts[k].point);
  }
  for (int l = 0; l < 5; ++l) {
    std::sort(links[l].begin(), links[l].end());
    CHECK(links[l] == want.contacts[l]);
  }
  return got;
}

// A named test object.
struct Obj {
  const char* name;
  Cloud cloud;
};

// 3,000 points in six spherical clusters of random radii (2-20 mm) about
// random centres in a 6 cm cube, normals pointing out of each cluster: no
// surface structure for the search's bounds to exploit.
Cloud random_clusters(sgtest::Rng& rng) {
  Cloud blob;
  for (int k = 0; k < 6; ++k) {
    const Vec3 c = rng.in_box(Vec3::Constant(-0.03), Vec3::Constant(0.03));
    for (int i = 0; i < 500; ++i) {
      const Vec3 u = rng.unit();
      blob.add(c + rng.uniform(0.002, 0.02) * u, u);
    }
  }
  return blob;
}

// An octree on cloud c (normals given) with leaves of at most `bucket`
// points, and its oriented node frames when `frames`.
std::unique_ptr<Tree> tree_for(const Cloud& c, std::uint32_t bucket, bool frames) {
  auto tree = std::make_unique<Tree>();
  OctreeParams op;
  op.bucket_size = bucket;
  REQUIRE(tree->build(c.view(true), op) == Status::kOk);
  if (frames) REQUIRE(tree->compute_frames() == Status::kOk);
  return tree;
}

// check_against_reference's max_objects for every object it knows.
constexpr std::size_t kEveryObject = std::numeric_limits<std::size_t>::max();

// Compares find_contacts with sgtest::slicing_reference for gripper g and
// slice parameters sp over the first max_objects objects of the list below
// (one or more of each class); see the test cases below.
void check_against_reference(const GripperModel& g, const SliceParams& sp, std::uint64_t seed,
                             std::size_t max_objects) {
  // Every candidate's outcome, joint angles, stop reasons and contact points
  // equal those of sgtest::slicing_reference (every point tested, true angles),
  // for objects of each class, start poses from the pool and random ones, and
  // octrees of several bucket sizes (deep and shallow trees prune differently).
  sgtest::Rng rng(seed);
  std::vector<Obj> objs;
  objs.push_back({"sphere r=40 mm", sgtest::fibonacci_sphere(4000, Real(0.04))});
  objs.push_back({"cylinder r=30 mm", sgtest::cylinder_surface(rng, 4000, Real(0.03), Real(0.2))});
  objs.push_back({"box 120x80x30 mm", sgtest::box_surface(rng, 4000, Vec3(0.06, 0.04, 0.015))});
  objs.push_back({"small cube 30 mm", sgtest::box_surface(rng, 1500, Vec3(0.015, 0.015, 0.015))});
  objs.push_back({"plate 160x120x6 mm", sgtest::box_surface(rng, 4000, Vec3(0.08, 0.06, 0.003))});
  objs.push_back({"random clusters", random_clusters(rng)});
  if (objs.size() > max_objects) objs.resize(max_objects);
  std::size_t compared = 0, touched = 0;
  for (const Obj& o : objs) {
    ObjectFrame f;
    REQUIRE(analyse_object(o.cloud.view(), g, ClassifierParams{}, &f) == Status::kOk);
    std::vector<GraspCandidate> pool(2000);
    std::size_t n = 0;
    REQUIRE(generate_pool(f, g, PoolParams{}, Span<GraspCandidate>(pool.data(), pool.size()), &n) == Status::kOk);
    pool.resize(n);
    // Random start poses around the object, some fixed-standoff.
    for (int k = 0; k < 60; ++k) {
      GraspCandidate c = pool[static_cast<std::size_t>(k) % n];
      const Vec3 axis = rng.unit();
      c.start.R = (Eigen::AngleAxis<Real>(rng.uniform(0, 2 * kPi), axis).toRotationMatrix() * c.start.R).eval();
      const Real back = rng.uniform(0.03, 0.12);  // one draw per statement: the same on every platform
      const Vec3 jitter = rng.in_box(Vec3::Constant(-0.02), Vec3::Constant(0.02));
      c.start.t = f.centroid - c.start.R.col(2) * back + jitter;
      c.fixed_standoff = (k % 5 == 0);
      c.max_advance = rng.uniform(0, 0.1);
      pool.push_back(c);
    }
    // Each bucket size with the nodes' axis-aligned boxes only, and with
    // their oriented frames too (compute_frames(), as plan() does).
    struct Variant {
      std::uint32_t bucket;
      bool frames;
    };
    for (const Variant var : {Variant{1, false}, Variant{4, false}, Variant{16, false},
                              Variant{64, false}, Variant{1, true}, Variant{4, true},
                              Variant{16, true}, Variant{64, true}}) {
      const bool frames = var.frames;
      CAPTURE(o.name);
      CAPTURE(var.bucket);
      CAPTURE(frames);
      const auto tree = tree_for(o.cloud, var.bucket, frames);
      CHECK(tree->has_frames() == frames);
      for (std::size_t i = 0; i < pool.size(); ++i) {
        CAPTURE(i);
        ++compared;
        if (expect_reference(*tree, o.cloud, g, pool[i], sp).outcome == Outcome::kBothFingers) ++touched;
      }
    }
  }
  MESSAGE("compared " << compared << " searches, " << touched << " with both fingers");
  // The comparison is not all empty slices and collisions. The wide-set
  // fingers reach both sides of about a quarter of their searches (2,088 of
  // 8,224 at SLICEGRASP_SEED=4, 1,800 of 7,232 at 6), the other grippers most.
  CHECK(touched > compared / 8);
}

}  // namespace

TEST_CASE("slicing: the octree searches give the brute-force reference's answers") {
  check_against_reference(default_gripper(), SliceParams{}, sgtest::g_seed + 31, kEveryObject);
}

TEST_CASE("slicing: the reference's answers with wide-set fingers that turn past 90 degrees") {
  // Fingers set so wide that they never meet at the mid-plane, with joint
  // limits past 90 degrees: the links reach points behind their pivots, where
  // the pseudo-angle falls as the distance from the link's line grows (a node
  // bound taken at the smallest distance would then be too high).
  GripperModel g = default_gripper();
  g.finger_spacing = Real(0.25);
  g.palm_width = Real(0.27);
  g.finger.proximal_limits = JointLimits{deg(-20), deg(150)};
  g.finger.distal_limits = JointLimits{deg(0), deg(170)};
  REQUIRE(ok(g.validate()));
  check_against_reference(g, SliceParams{}, sgtest::g_seed + 41, kEveryObject);
}

TEST_CASE("slicing: the contact stage measures the points the phases set aside, and traverses only when it must") {
  // On a sphere with the default gripper and parameters, no buffer of
  // set-aside points fills and no band widens: the contact stage never needs
  // a traversal of its own. With a palm thinner than tol (points behind its
  // back can touch it) every candidate that reaches the contact stage does.
  const Cloud c = sgtest::fibonacci_sphere(4000, Real(0.04));
  auto tree = std::make_unique<Tree>();
  REQUIRE(tree->build(c.view(true)) == Status::kOk);
  REQUIRE(tree->compute_frames() == Status::kOk);
  GripperModel g = default_gripper();
  const std::vector<GraspCandidate> pool = default_pool(c, g);
  const std::size_t n = pool.size();
  std::vector<GraspContacts> res;
  const PoolSummary sum = contacts_for(*tree, g, pool, res);
  CHECK(sum.both_fingers == n);
  CHECK(sum.contact_traversals == 0);
  g.palm_thickness = Real(0.2e-3);
  const PoolSummary thin = contacts_for(*tree, g, pool, res);
  CHECK(thin.contact_traversals == n - thin.start_collision - thin.empty_slice);
  CHECK(thin.contact_traversals > 0);
  for (std::size_t i = 0; i < n; ++i) CHECK(res[i].contact_traversal == (res[i].outcome != Outcome::kStartCollision &&
                                                                          res[i].outcome != Outcome::kEmptySlice));
}

TEST_CASE("slicing: the reference's answers with a palm thinner than the contact tolerance and a wide patch") {
  // Points behind a palm thinner than tol can touch its face, and a patch
  // tolerance equal to tol keeps every touching point: both send the contact
  // stage back to its own traversal or widen the bands the phases keep.
  GripperModel g = default_gripper();
  g.palm_thickness = Real(0.2e-3);
  SliceParams sp;
  sp.patch_tolerance = sp.contact_tolerance;
  check_against_reference(g, sp, sgtest::g_seed + 37, 3);  // the sphere, the cylinder and the box
}

TEST_CASE("slicing: the reference's answers with a patch tolerance of zero") {
  // Each link's patch is then its closest point alone: the contact stage's
  // own traversal narrows its box test to that point's distance exactly.
  SliceParams sp;
  sp.patch_tolerance = 0;
  check_against_reference(default_gripper(), sp, sgtest::g_seed + 59, kEveryObject);
}

TEST_CASE("slicing: the reference's answers with a patch as wide as the contact tolerance") {
  // The default palm, so the phases' set-aside points are measured (a palm
  // thinner than tol, above, always sends the contact stage to its traversal):
  // the bands must not narrow below tol once a link touches.
  SliceParams sp;
  sp.patch_tolerance = sp.contact_tolerance;
  check_against_reference(default_gripper(), sp, sgtest::g_seed + 43, 3);
}

TEST_CASE("slicing: the reference's answers with wide tolerances, from close random starts") {
  // 3 mm to touch, 1 mm patches: many points lie within tol behind a link at
  // its start (touching at once), a band may have to widen again after its
  // link touched, and the bands hold many points. The pool's candidates
  // first, then start poses of any orientation, from inside the object to
  // 10 cm out, on sparse clouds where few points decide each stage.
  SliceParams sp;
  sp.contact_tolerance = Real(3e-3);
  sp.patch_tolerance = Real(1e-3);
  const GripperModel g = default_gripper();
  check_against_reference(g, sp, sgtest::g_seed + 47, kEveryObject);
  sgtest::Rng rng(sgtest::g_seed + 53);
  std::vector<Obj> objs;
  objs.push_back({"sphere r=40 mm", sgtest::fibonacci_sphere(4000, Real(0.04))});
  {
    Cloud sparse;  // 60 points scattered in a 10 cm cube
    for (int i = 0; i < 60; ++i) sparse.add(rng.in_box(Vec3::Constant(-0.05), Vec3::Constant(0.05)), Vec3::UnitZ());
    objs.push_back({"60 scattered points", sparse});
  }
  objs.push_back({"random clusters", random_clusters(rng)});
  std::size_t compared = 0, touched = 0;
  for (const Obj& o : objs) {
    for (const std::uint32_t bucket : {1u, 8u, 64u}) {
      for (const bool frames : {false, true}) {
        CAPTURE(o.name);
        CAPTURE(bucket);
        CAPTURE(frames);
        const auto tree = tree_for(o.cloud, bucket, frames);
        for (int k = 0; k < 200; ++k) {
          GraspCandidate c;
          c.start.R = sgtest::random_rotation(rng);
          const Real back = rng.uniform(0.0, 0.1);  // one draw per statement: the same on every platform
          const Vec3 jitter = rng.in_box(Vec3::Constant(-0.03), Vec3::Constant(0.03));
          c.start.t = -c.start.R.col(2) * back + jitter;
          c.theta1_open = g.finger.open_proximal;
          c.theta2_open = g.finger.open_distal;
          c.fixed_standoff = (k % 3 == 0);
          c.max_advance = rng.uniform(0, 0.1);
          CAPTURE(k);
          ++compared;
          if (expect_reference(*tree, o.cloud, g, c, sp).outcome == Outcome::kBothFingers) ++touched;
        }
      }
    }
  }
  MESSAGE("compared " << compared << " random starts, " << touched << " with both fingers");
  CHECK(touched > compared / 10);
}

TEST_CASE("slicing: the reference's palm patch on a face tilted across the palm, at a fixed standoff and advancing") {
  // 25 points of a flat face under the palm (|x| <= 20 mm: clear of the
  // knuckles), tilted about x so that their gap to the palm face runs across
  // the palm's depth. At a fixed standoff the palm may start inside by less
  // than tol: the closest points are then not those of the smallest gap, and
  // the patch is that of the smallest |gap|. Advancing, the palm stops on the
  // face's lowest row. So few points fit the buffers of set-aside points, so
  // the search measures those (a dense face would fill them and send the
  // contact stage to its own traversal).
  const GripperModel g = default_gripper();
  const SliceParams sp;
  std::size_t palm_patches = 0;
  for (const Real slope : {Real(0.02), Real(0.035)}) {
    for (const Real off : {Real(-0.1e-3), Real(0), Real(0.1e-3), Real(0.5e-3)}) {
      Cloud face;
      const Vec3 n = Vec3(0, -slope, 1).normalized();
      for (int ix = -2; ix <= 2; ++ix) {
        for (int iy = -2; iy <= 2; ++iy) {
          const Real y = Real(iy) * Real(5e-3);
          face.add(Vec3(Real(ix) * Real(10e-3), y, slope * y + off), n);
        }
      }
      auto tree = std::make_unique<Tree>();
      REQUIRE(tree->build(face.view(true)) == Status::kOk);
      REQUIRE(tree->compute_frames() == Status::kOk);
      for (const bool fixed : {true, false}) {
        CAPTURE(slope);
        CAPTURE(off);
        CAPTURE(fixed);
        GraspCandidate c;
        c.start = Pose{Mat3::Identity(), Vec3::Zero()};
        c.theta1_open = g.finger.open_proximal;
        c.theta2_open = g.finger.open_distal;
        c.fixed_standoff = fixed;
        c.max_advance = fixed ? Real(0) : Real(0.02);
        const GraspContacts got = expect_reference(*tree, face, g, c, sp);
        REQUIRE(got.outcome != Outcome::kStartCollision);
        palm_patches += got.palm_contact ? 1 : 0;
      }
    }
  }
  CHECK(palm_patches == 16);  // every case touches the palm: the comparison covers its patch
}
