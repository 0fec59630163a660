// test_pool.cpp — pool sizes per class (counted by hand) and the geometry of each candidate.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "slicegrasp/pool.hpp"
#include "support/precision.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {

struct Built {
  sgtest::Cloud cloud;
  ObjectFrame frame;
  std::vector<GraspCandidate> pool;
};

Built make(sgtest::Cloud c, const PoolParams& p = {}) {
  Built b{std::move(c), {}, {}};
  const GripperModel g = default_gripper();
  REQUIRE(analyse_object(b.cloud.view(), g, ClassifierParams{}, &b.frame) == Status::kOk);
  b.pool.resize(4096);
  std::size_t n = 0;
  REQUIRE(generate_pool(b.frame, g, p, Span<GraspCandidate>(b.pool.data(), b.pool.size()), &n) == Status::kOk);
  b.pool.resize(n);
  return b;
}

void check_common(const Built& b) {
  const GripperModel g = default_gripper();
  for (const GraspCandidate& c : b.pool) {
    CHECK((c.start.R.transpose() * c.start.R - Mat3::Identity()).norm() < sgtest::tol(1e-12));
    CHECK(c.start.R.determinant() == doctest::Approx(1).epsilon(sgtest::tol(1e-12)));
    CHECK(c.theta1_open == g.finger.open_proximal);
    CHECK(c.theta2_open == g.finger.open_distal);
  }
}

// Every object point lies ahead (gripper z) of every part of the open gripper
// (advancing candidates; a pinch twin is held at its standoff instead).
void check_starts_outside(const Built& b, Real open_height) {
  for (const GraspCandidate& c : b.pool) {
    if (c.fixed_standoff) continue;
    Real zmin = 1e9;
    for (std::size_t i = 0; i < b.cloud.size(); ++i) zmin = std::min(zmin, c.start.to_gripper(b.cloud.point(i)).z());
    CHECK(zmin >= open_height + PoolParams{}.clearance - 1e-9);
  }
}

// Half-width of the cloud across the fingers of candidate c, from `centre`:
// the points' own support along +x and -x (the pool bounds it from the
// principal box and the bounding radius, which can only be larger).
Real points_half_width(const Built& b, const GraspCandidate& c, const Vec3& centre) {
  Real plus = 0, minus = 0;
  for (std::size_t i = 0; i < b.cloud.size(); ++i) {
    const Real x = (b.cloud.point(i) - centre).dot(c.start.R.col(0));
    plus = std::max(plus, x);
    minus = std::max(minus, -x);
  }
  return std::max(plus, minus);
}

// The principal box's reach from `centre` along u, by enumerating its 8
// corners (the pool sums per-axis supports), capped by `cap`.
Real box_reach(const ObjectFrame& f, const Vec3& centre, const Vec3& u, Real cap) {
  Real best = std::numeric_limits<Real>::lowest();
  for (int k = 0; k < 8; ++k) {
    const Vec3 q((k & 1) ? f.extent_hi.x() : f.extent_lo.x(), (k & 2) ? f.extent_hi.y() : f.extent_lo.y(),
                 (k & 4) ? f.extent_hi.z() : f.extent_lo.z());
    best = std::max(best, (f.centroid + f.axes * q - centre).dot(u));
  }
  return std::min(cap, best);
}

// A pinch twin: right after its advancing (or 3-D small) original, the same
// orientation, held (no advance) at pinch_standoff() of the box's half-width
// across the fingers, with every object point ahead of the knuckle tops.
void check_twin(const Built& b, const GraspCandidate& orig, const GraspCandidate& twin,
                const Vec3& centre, Real cap) {
  const GripperModel g = default_gripper();
  CHECK(twin.fixed_standoff);
  CHECK(twin.pinch_twin);
  CHECK_FALSE(orig.pinch_twin);
  CHECK(twin.max_advance == 0);
  CHECK(twin.sampler == orig.sampler);
  CHECK((twin.start.R - orig.start.R).norm() == 0);
  const Vec3 x = twin.start.R.col(0), z = twin.start.R.col(2);
  const Real d = (centre - twin.start.t).dot(z);
  CHECK(((centre - twin.start.t) - d * z).norm() < sgtest::tol(1e-12));
  const Real plus = box_reach(b.frame, centre, x, cap), minus = box_reach(b.frame, centre, -x, cap);
  const Real r = std::max(plus, minus);
  if (b.frame.cls != ObjectClass::k3DSmall) CHECK(plus + minus < palm_grasp_min_width(g));
  CHECK(d == doctest::Approx(pinch_standoff(g, r)).epsilon(sgtest::tol(1e-9)));
  CHECK(points_half_width(b, twin, centre) <= r + sgtest::tol(1e-9));  // the box bounds the points
  Real zmin = 1e9;
  for (std::size_t i = 0; i < b.cloud.size(); ++i) zmin = std::min(zmin, twin.start.to_gripper(b.cloud.point(i)).z());
  CHECK(zmin > g.finger.knuckle_height);
}

// The twin rule of pool.hpp over a whole pool: an original is followed by a
// twin exactly when the box's width across the fingers is below
// palm_grasp_min_width() (always for 3-D small) and the box's reach toward
// the palm stays below pinch_standoff() - knuckle_height (the default open
// fingers stay outside |x| <= 28.8 mm); each twin as
// check_twin() says. centre_of(c): the sampler's centre for c; cap_of(c): its
// cap. Returns the number of twins.
template <class Centre, class Cap>
std::size_t check_twins(const Built& b, Centre centre_of, Cap cap_of) {
  const GripperModel g = default_gripper();
  const Real w = b.frame.cls == ObjectClass::k3DSmall ? std::numeric_limits<Real>::infinity()
                                                      : palm_grasp_min_width(g);
  std::size_t twins = 0;
  for (std::size_t i = 0; i < b.pool.size(); ++i) {
    const GraspCandidate& c = b.pool[i];
    if (c.pinch_twin) continue;
    const Vec3 centre = centre_of(c);
    const Real cap = cap_of(c);
    const Vec3 x = c.start.R.col(0), z = c.start.R.col(2);
    const Real plus = box_reach(b.frame, centre, x, cap), minus = box_reach(b.frame, centre, -x, cap);
    const Real r = std::max(plus, minus);
    const bool want = plus + minus < w &&
                      box_reach(b.frame, centre, -z, cap) < pinch_standoff(g, r) - g.finger.knuckle_height;
    const bool has = i + 1 < b.pool.size() && b.pool[i + 1].pinch_twin;
    CAPTURE(i);
    CHECK(has == want);
    if (has) {
      ++twins;
      check_twin(b, c, b.pool[i + 1], centre, cap);
    }
  }
  return twins;
}

// The sampler's centre of candidate c: the centroid, or for the cylinder
// sampler the point of the e1 axis in c's finger plane.
Vec3 sampler_centre(const Built& b, const GraspCandidate& c) {
  if (c.sampler != Sampler::kCylinder) return b.frame.centroid;
  const Vec3 e1 = b.frame.axes.col(0);
  return b.frame.centroid + (c.start.t - b.frame.centroid).dot(e1) * e1;
}
Real sampler_cap(const Built& b, const GraspCandidate& c) {
  return c.sampler == Sampler::kCylinder ? b.frame.radius_about_e1 : b.frame.rho;
}
std::size_t check_twins(const Built& b) {
  return check_twins(b, [&](const GraspCandidate& c) { return sampler_centre(b, c); },
                     [&](const GraspCandidate& c) { return sampler_cap(b, c); });
}

Real open_height() {
  const GripperModel g = default_gripper();
  const FingerPoints p = finger_points(g, 0, g.finger.open_proximal, g.finger.open_distal);
  return std::max({g.finger.knuckle_height, p.distal_joint.y(), p.tip.y()});
}

}  // namespace

TEST_CASE("pool: 3-D large, sphere sampling") {
  // step 30 deg: rings at 0..180 deg hold max(1, round(12 sin phi)) = 1, 6, 10, 12, 10, 6, 1
  // directions = 46; 4 rolls -> 184 candidates.
  const Built b = make(sgtest::fibonacci_sphere(3000, Real(0.045)));
  REQUIRE(b.frame.cls == ObjectClass::k3DLarge);
  CHECK(b.pool.size() == 184);
  check_common(b);
  check_starts_outside(b, open_height());
  CHECK(check_twins(b) == 0);  // 90 mm across
  for (const GraspCandidate& c : b.pool) {
    CHECK(c.sampler == Sampler::kSphere);
    const Vec3 to_c = b.frame.centroid - c.start.t;
    CHECK((to_c.normalized() - c.start.R.col(2)).norm() < sgtest::tol(1e-9));  // radial approach
    CHECK(c.max_advance == doctest::Approx(to_c.norm()));
    CHECK_FALSE(c.fixed_standoff);
  }
  SUBCASE("a coarser rate: 45 deg, 2 rolls -> (1+6+8+6+1) * 2 = 44") {
    PoolParams p;
    p.sphere_step = sgtest::kPi / 4;
    p.sphere_rolls = 2;
    // rings 0,45,90,135,180: round(8 sin) = 0->1, 5.66->6, 8, 6, 0->1 = 22 directions
    CHECK(make(sgtest::fibonacci_sphere(3000, Real(0.045)), p).pool.size() == 44);
  }
}

TEST_CASE("pool: 1-D, cylinder sampling around the major axis") {
  sgtest::Rng rng(sgtest::g_seed);
  // length 250 mm: usable 250 - 20 = 230 mm, floor(230/20) + 1 = 12 stations x 12 azimuths;
  // 40 mm across, narrower than palm_grasp_min_width() (57.6 mm): each gets a pinch twin.
  const Built b = make(sgtest::cylinder_surface(rng, 8000, Real(0.02), Real(0.25), Vec3(1, 1, 0).normalized()));
  REQUIRE(b.frame.cls == ObjectClass::k1D);
  CHECK(b.pool.size() == 2 * 144);
  check_common(b);
  check_starts_outside(b, open_height());
  const Vec3 e1 = b.frame.axes.col(0);
  CHECK(check_twins(b) == 144);
  for (std::size_t i = 0; i < b.pool.size(); i += 2) CHECK_FALSE(b.pool[i].fixed_standoff);
  SUBCASE("pinch_twins off: the samplers' pool") {
    PoolParams p;
    p.pinch_twins = false;
    sgtest::Rng rng2(sgtest::g_seed);
    const Built o = make(sgtest::cylinder_surface(rng2, 8000, Real(0.02), Real(0.25), Vec3(1, 1, 0).normalized()), p);
    CHECK(o.pool.size() == 144);
    for (const GraspCandidate& c : o.pool) CHECK_FALSE((c.fixed_standoff || c.pinch_twin));
  }
  SUBCASE("a pool too small for the twins reports the exact size") {
    const GripperModel g = default_gripper();
    std::vector<GraspCandidate> small(200);  // holds the 144 without twins
    std::size_t n = 0;
    CHECK(generate_pool(b.frame, g, PoolParams{}, Span<GraspCandidate>(small.data(), small.size()), &n) ==
          Status::kCapacityExceeded);
    CHECK(n == 2 * 144);
  }
  SUBCASE("70 mm across: no twins") {
    sgtest::Rng rng2(sgtest::g_seed);
    const Built w = make(sgtest::cylinder_surface(rng2, 8000, Real(0.035), Real(0.25), Vec3(1, 1, 0).normalized()));
    REQUIRE(w.frame.cls == ObjectClass::k1D);
    CHECK(w.pool.size() == 144);
    for (const GraspCandidate& c : w.pool) CHECK_FALSE((c.fixed_standoff || c.pinch_twin));
  }
  for (const GraspCandidate& c : b.pool) {
    CHECK(c.sampler == Sampler::kCylinder);
    CHECK(std::abs(c.start.R.col(1).dot(e1)) == doctest::Approx(1));  // finger plane normal = major axis
    CHECK(std::abs(c.start.R.col(2).dot(e1)) < sgtest::tol(1e-12));  // radial approach
    // approach line passes through the axis
    const Vec3 d = c.start.t - b.frame.centroid;
    const Vec3 radial = d - d.dot(e1) * e1;
    CHECK((radial.normalized() + c.start.R.col(2)).norm() < sgtest::tol(1e-9));
  }
}

TEST_CASE("pool: 2-D, enclosing circle approached from the edges") {
  sgtest::Rng rng(sgtest::g_seed + 1);
  const Built b = make(sgtest::box_surface(rng, 8000, Vec3(0.07, 0.035, 0.004)));
  REQUIRE(b.frame.cls == ObjectClass::k2D);
  // 360 / 10 deg = 36; 8 mm across the fingers, so a twin wherever the plate is
  // less deep toward the palm than pinch_standoff(4 mm) - 20 mm = 78.7 mm: the
  // nominal plate at most 78.3 mm, so all but a few diagonals of the sampled one.
  const std::size_t twins = check_twins(b);
  CHECK(twins > 0);
  CHECK(b.pool.size() == 36 + twins);
  check_common(b);
  check_starts_outside(b, open_height());
  for (const GraspCandidate& c : b.pool) {
    CHECK(c.sampler == Sampler::kCircle);
    CHECK(std::abs(c.start.R.col(0).dot(b.frame.axes.col(2))) == doctest::Approx(1));  // close across the plate
    CHECK(std::abs(c.start.R.col(2).dot(b.frame.axes.col(2))) < sgtest::tol(1e-12));
  }
}

TEST_CASE("pool: 3-D small, sphere and cylinder at half the rate, fixed standoff") {
  sgtest::Rng rng(sgtest::g_seed + 2);
  // sphere at 60 deg: 1 + 5 + 5 + 1 = 12 directions x 4 rolls = 48; cylinder at 60 deg:
  // 6 azimuths x 1 station (20 mm cube, usable length 0) = 6. Total 54, each followed
  // by its pinch twin: 108.
  const Built b = make(sgtest::box_surface(rng, 3000, Vec3::Constant(0.01)));
  REQUIRE(b.frame.cls == ObjectClass::k3DSmall);
  CHECK(b.pool.size() == 2 * 54);
  check_common(b);
  const GripperModel g = default_gripper();
  std::size_t spheres = 0;
  for (std::size_t i = 0; i + 1 < b.pool.size(); i += 2) {
    const GraspCandidate& c = b.pool[i];
    CHECK(c.fixed_standoff);
    CHECK(c.max_advance == 0);
    CHECK((c.start.t - b.frame.centroid).norm() ==
          doctest::Approx(g.finger.knuckle_height + g.finger.proximal_length));
    spheres += c.sampler == Sampler::kSphere;
  }
  CHECK(spheres == 48);
  CHECK(check_twins(b) == 54);
  SUBCASE("a given standoff: no twins") {
    PoolParams p;
    p.standoff = Real(0.08);
    sgtest::Rng rng2(sgtest::g_seed + 2);
    const Built s = make(sgtest::box_surface(rng2, 3000, Vec3::Constant(0.01)), p);
    CHECK(s.pool.size() == 54);
    for (const GraspCandidate& c : s.pool) {
      CHECK_FALSE(c.pinch_twin);
      CHECK((c.start.t - s.frame.centroid).norm() == doctest::Approx(0.08));
    }
  }
}

// The two closed forms of gripper.hpp against a brute-force sweep of the
// straight finger (finger 1, x > 0) closing in the finger plane.
namespace {
// First theta1 (from the open angle, steps of 1e-5 rad) at which finger 1's
// straight segment comes within r of (0, cy); NaN if none before the limit.
// *t: the touch point's distance from the knuckle.
Real first_touch(const GripperModel& g, Real cy, Real r, Real* t) {
  const FingerModel& f = g.finger;
  for (Real th = f.open_proximal; th <= f.proximal_limits.hi; th += Real(1e-5)) {
    const FingerPoints p = finger_points(g, 1, th, 0);
    const Vec2 k = p.proximal_joint, u = (p.tip - k).normalized();
    const Vec2 c(0, cy);
    const Real s = std::min(g.finger_reach(), std::max(Real(0), (c - k).dot(u)));
    if ((k + s * u - c).norm() <= r) {
      *t = s;
      return th;
    }
  }
  return std::numeric_limits<Real>::quiet_NaN();
}
// theta1 at which the straight fingertip reaches x = 0
Real meet_angle(const GripperModel& g) { return std::asin(g.finger_spacing * Real(0.5) / g.finger_reach()); }
}  // namespace

TEST_CASE("gripper: palm_grasp_min_width() and pinch_standoff() against a swept finger") {
  const GripperModel g = default_gripper();
  const Real w = palm_grasp_min_width(g);
  CHECK(w == doctest::Approx(0.0576).epsilon(0.002));  // the number gripper.hpp states
  const Real meet = meet_angle(g);
  Real t = 0;
  // A disc resting on the palm (centre at its radius): a little wider than w is touched
  // before the fingertips meet, a little narrower is not.
  const Real above = first_touch(g, w / 2 + Real(0.0005), w / 2 + Real(0.0005), &t);
  CHECK(above < meet);
  const Real below = first_touch(g, w / 2 - Real(0.0005), w / 2 - Real(0.0005), &t);
  CHECK(!(below < meet));
  // Pinch: the disc at pinch_standoff() is first touched on the distal link, at
  // t = max(L - r, L1 + L2/2), before the fingertips meet, with the tip on its own side.
  for (const Real r : {Real(0.003), Real(0.005), Real(0.01), Real(0.015), Real(0.02), Real(0.025), Real(0.028)}) {
    CAPTURE(r);
    const Real d = pinch_standoff(g, r);
    const Real th = first_touch(g, d, r + Real(1e-7), &t);
    REQUIRE(th < meet);
    const Real want_t = std::max(g.finger_reach() - r, g.finger.proximal_length + g.finger.distal_length / 2);
    CHECK(t == doctest::Approx(want_t).epsilon(0.01));
    CHECK(t > g.finger.proximal_length);
    CHECK(finger_points(g, 1, th, 0).tip.x() > 0);
  }
}

TEST_CASE("pool: no twin where the object would reach past the knuckle tops") {
  // A 40 x 95 x 160 mm block (2-D): 40 mm across the fingers, but 47.5 to 93 mm
  // deep toward the palm, and pinch_standoff(20 mm) - 20 mm is 63.8 mm: the
  // approaches across the long side get twins, those toward the ends do not.
  sgtest::Rng rng(sgtest::g_seed + 5);
  const Built b = make(sgtest::box_surface(rng, 9000, Vec3(0.02, 0.0475, 0.08)));
  const GripperModel g = default_gripper();
  std::size_t narrow = 0;
  for (const GraspCandidate& c : b.pool) {
    if (c.pinch_twin) continue;
    const Vec3 x = c.start.R.col(0);
    narrow += box_reach(b.frame, b.frame.centroid, x, b.frame.rho) +
                  box_reach(b.frame, b.frame.centroid, -x, b.frame.rho) <
              palm_grasp_min_width(g);
  }
  const std::size_t twins = check_twins(b);
  MESSAGE("narrow originals " << narrow << ", twins " << twins);
  CHECK(twins > 0);
  CHECK(narrow > twins);  // some narrow ones are too deep
}

TEST_CASE("pool: capacity and argument errors") {
  const sgtest::Cloud s = sgtest::fibonacci_sphere(2000, Real(0.045));
  ObjectFrame f;
  const GripperModel g = default_gripper();
  REQUIRE(analyse_object(s.view(), g, ClassifierParams{}, &f) == Status::kOk);
  std::vector<GraspCandidate> out(100);
  std::size_t n = 0;
  CHECK(generate_pool(f, g, PoolParams{}, Span<GraspCandidate>(out.data(), out.size()), &n) == Status::kCapacityExceeded);
  CHECK(n == 184);  // tells the caller what it needs
  PoolParams bad;
  bad.sphere_step = 0;
  CHECK(generate_pool(f, g, bad, Span<GraspCandidate>(out.data(), out.size()), &n) == Status::kInvalidArgument);
  bad = PoolParams{};
  bad.sphere_rolls = 0;
  CHECK(generate_pool(f, g, bad, Span<GraspCandidate>(out.data(), out.size()), &n) == Status::kInvalidArgument);
  GripperModel gb = g;
  gb.tendon.distal_stiffness = gb.tendon.proximal_stiffness;  // k2/k1 = 1 breaks the closing order
  const char* why = nullptr;
  CHECK(gb.validate(&why) == Status::kInvalidArgument);
  CHECK(std::string(why).find("k2/k1") != std::string::npos);
  CHECK(generate_pool(f, gb, PoolParams{}, Span<GraspCandidate>(out.data(), out.size()), &n) == Status::kInvalidArgument);
}

TEST_CASE("pool: a pool far beyond any capacity is sized in closed form, never looped or cast past range") {
  // These used to loop over the would-be pool (1e11 candidates: minutes) or
  // cast a Real above SIZE_MAX to size_t (undefined; in practice 0 stations).
  const GripperModel g = default_gripper();
  std::vector<GraspCandidate> out(16);
  const Span<GraspCandidate> buf(out.data(), out.size());
  std::size_t n = 0;
  ObjectFrame big;
  big.rho = Real(0.05);
  big.cls = ObjectClass::k3DLarge;
  PoolParams p;
  p.sphere_step = Real(1e-5);
  p.sphere_rolls = 1;
  CHECK(generate_pool(big, g, p, buf, &n) == Status::kCapacityExceeded);
  // samples a step apart on the unit sphere: about its area / step^2
  const double area_count = 4 * 3.141592653589793 / (1e-5 * 1e-5);
  CHECK(static_cast<double>(n) == doctest::Approx(area_count).epsilon(0.01));
  p.sphere_step = Real(1e-30);
  CHECK(generate_pool(big, g, p, buf, &n) == Status::kCapacityExceeded);
  CHECK(n == std::numeric_limits<std::size_t>::max());
  p = PoolParams{};
  p.sphere_rolls = 4000000000u;
  CHECK(generate_pool(big, g, p, buf, &n) == Status::kCapacityExceeded);
  CHECK(n > std::size_t(4000000000u));
  // a bar 2,000 km long (a units mistake): 12 azimuths x floor((L - w) / axial) + 1 stations
  ObjectFrame bar;
  bar.rho = Real(1e6);
  bar.cls = ObjectClass::k1D;
  bar.extent_lo.x() = Real(-1e6);
  bar.extent_hi.x() = Real(1e6);
  p = PoolParams{};
  p.cylinder_step = Real(2 * 3.141592653589793 / 12);
  p.cylinder_axial_step = Real(0.02);
  CHECK(generate_pool(bar, g, p, buf, &n) == Status::kCapacityExceeded);
  const long double stations =
      std::floor((2e6L - static_cast<long double>(g.finger.link_width)) / 0.02L) + 1;
  CHECK(static_cast<long double>(n) == doctest::Approx(static_cast<double>(12 * stations)).epsilon(1e-6));  // float: Real rounding
  // (1e30 m: finite in float too; its 1.2e33 candidates saturate)
  bar.extent_lo.x() = Real(-1e30);
  bar.extent_hi.x() = Real(1e30);
  CHECK(generate_pool(bar, g, p, buf, &n) == Status::kCapacityExceeded);
  CHECK(n == std::numeric_limits<std::size_t>::max());
  // a 3-D small pool's axial step times the rate factor must stay finite (it gave NaN poses)
  ObjectFrame small = big;
  small.cls = ObjectClass::k3DSmall;
  PoolParams overflow;
  overflow.cylinder_axial_step = Real(2);
  overflow.small_rate_factor = std::numeric_limits<Real>::max();
  CHECK(generate_pool(small, g, overflow, buf, &n) == Status::kInvalidArgument);
  // a frame with a NaN part gave NaN poses as kOk
  ObjectFrame nan_frame = big;
  nan_frame.centroid.x() = std::numeric_limits<Real>::quiet_NaN();
  CHECK(generate_pool(nan_frame, g, PoolParams{}, buf, &n) == Status::kInvalidArgument);
  // axes that are no rotation were copied into every candidate's R (2 I gave
  // scaled poses, 0 all-zero ones, both as kOk)
  for (const ObjectClass cls : {ObjectClass::k1D, ObjectClass::k2D, ObjectClass::k3DLarge, ObjectClass::k3DSmall}) {
    ObjectFrame turned = big;  // a proper rotation is a frame like any other
    turned.cls = cls;
    turned.axes = Eigen::AngleAxis<Real>(Real(0.7), Vec3(1, 2, 3).normalized()).toRotationMatrix();
    CAPTURE(static_cast<int>(cls));
    const Status s = generate_pool(turned, g, PoolParams{}, buf, &n);
    CHECK((s == Status::kOk || s == Status::kCapacityExceeded));  // 16 entries may be short
    Mat3 mirror = Mat3::Identity();
    mirror(2, 2) = -1;
    for (const Mat3& axes : {Mat3(Real(2) * Mat3::Identity()), Mat3(Mat3::Zero()), mirror}) {
      ObjectFrame warped = big;
      warped.cls = cls;
      warped.axes = axes;
      CHECK(generate_pool(warped, g, PoolParams{}, buf, &n) == Status::kInvalidArgument);
    }
  }
  // a class outside the enum is an argument error, not an empty pool
  ObjectFrame odd = big;
  odd.cls = static_cast<ObjectClass>(7);
  CHECK(generate_pool(odd, g, PoolParams{}, buf, &n) == Status::kInvalidArgument);
}
