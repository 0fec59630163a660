// test_normals.cpp — PCA normals against the analytic normals of a sphere.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "slicegrasp/normals.hpp"
#include "support/precision.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

TEST_CASE("normals: sampled sphere within 2 degrees of the true normals, oriented outward") {
  const Vec3 c(0.01, -0.02, 0.3);
  const sgtest::Cloud s = sgtest::fibonacci_sphere(5000, Real(0.04), c);
  auto tree = std::make_unique<Octree<5000, 5000>>();
  REQUIRE(tree->build(s.view()) == Status::kOk);
  std::vector<Real> out(3 * s.size());
  NormalParams p;
  p.k = 12;
  p.reference = c;
  std::size_t degenerate = 99;
  REQUIRE(estimate_normals(*tree, p, Span<Real>(out.data(), out.size()), &degenerate) == Status::kOk);
  CHECK(degenerate == 0);
  Real worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 truth = (s.point(i) - c).normalized();
    const Vec3 n(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
    CHECK(std::abs(n.norm() - 1) < sgtest::tol(1e-9));
    worst = std::max(worst, std::acos(std::min(Real(1), n.dot(truth))));
  }
  MESSAGE("worst normal error " << worst * 180 / sgtest::kPi << " deg");
  CHECK(worst * 180 / sgtest::kPi < 2.0);

  SUBCASE("toward a viewpoint flips the far side") {
    p.orientation = NormalOrientation::kTowardViewpoint;
    p.reference = c + Vec3(0, 0, 1);  // camera 1 m above
    REQUIRE(estimate_normals(*tree, p, Span<Real>(out.data(), out.size())) == Status::kOk);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 n(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
      CHECK(n.dot(p.reference - s.point(i)) >= 0);
    }
  }
}

TEST_CASE("normals: errors and degenerate neighbourhoods") {
  sgtest::Cloud line;
  for (int i = 0; i < 50; ++i) line.add(Vec3(Real(i) * 1e-3, 0, 0));
  auto tree = std::make_unique<Octree<100, 100>>();
  REQUIRE(tree->build(line.view()) == Status::kOk);
  Vec3 n;
  CHECK(estimate_normal_at(*tree, Vec3::Zero(), 12, &n) == Status::kDegenerate);  // a line has no normal
  CHECK(estimate_normal_at(*tree, Vec3::Zero(), 2, &n) == Status::kInvalidArgument);
  CHECK(estimate_normal_at(*tree, Vec3::Zero(), kMaxKnn + 1, &n) == Status::kInvalidArgument);
  std::vector<Real> out(3 * line.size());
  std::size_t degenerate = 0;
  CHECK(estimate_normals(*tree, NormalParams{}, Span<Real>(out.data(), out.size() - 1)) == Status::kCapacityExceeded);
  REQUIRE(estimate_normals(*tree, NormalParams{}, Span<Real>(out.data(), out.size()), &degenerate) == Status::kOk);
  CHECK(degenerate == line.size());
  // A degenerate point gets the unit direction from the reference, however far
  // it is: |dir| overflowed past about sqrt(max) (1e154 double, 1e19 float)
  // and gave zero normals as kOk.
  const Real far = std::sqrt(std::numeric_limits<Real>::max()) * Real(4);
  for (const NormalOrientation o : {NormalOrientation::kAwayFromCentroid, NormalOrientation::kTowardViewpoint}) {
    NormalParams far_ref;
    far_ref.reference = Vec3(far, far, 0);
    far_ref.orientation = o;
    CAPTURE(static_cast<int>(o));
    REQUIRE(estimate_normals(*tree, far_ref, Span<Real>(out.data(), out.size()), &degenerate) == Status::kOk);
    CHECK(degenerate == line.size());
    const Real sign = o == NormalOrientation::kAwayFromCentroid ? Real(-1) : Real(1);
    for (std::size_t i = 0; i < line.size(); ++i) {
      const Vec3 got(out[3 * i], out[3 * i + 1], out[3 * i + 2]);
      // the points lie within 5 cm of the origin: the direction is +-(1, 1, 0) / sqrt 2
      CHECK(got.x() == doctest::Approx(sign * std::sqrt(0.5)).epsilon(1e-6));
      CHECK(got.y() == doctest::Approx(sign * std::sqrt(0.5)).epsilon(1e-6));
      CHECK(got.z() == 0);
    }
  }
  NormalParams bad_orientation;
  bad_orientation.orientation = static_cast<NormalOrientation>(2);  // no such orientation: refused, not "toward"
  CHECK(estimate_normals(*tree, bad_orientation, Span<Real>(out.data(), out.size())) == Status::kInvalidArgument);
  auto empty = std::make_unique<Octree<10, 10>>();
  CHECK(estimate_normal_at(*empty, Vec3::Zero(), 12, &n) == Status::kEmptyInput);
}

TEST_CASE("has_direction: finite and not zero, with no norm to overflow") {
  CHECK(has_direction(Vec3(0, 0, 1)));
  CHECK(has_direction(Vec3(Real(-1e-30), 0, 0)));
  const Real big = std::numeric_limits<Real>::max();
  CHECK(has_direction(Vec3(big, big, big)));  // its norm is inf; the direction is (1,1,1)
  CHECK_FALSE(has_direction(Vec3::Zero()));
  CHECK_FALSE(has_direction(Vec3(0, Real(-0.0), 0)));
  CHECK_FALSE(has_direction(Vec3(std::numeric_limits<Real>::quiet_NaN(), 0, 1)));
  CHECK_FALSE(has_direction(Vec3(std::numeric_limits<Real>::infinity(), 0, 0)));
}

TEST_CASE("unit_direction: a unit vector at both ends of the Real range") {
  const Real big = std::numeric_limits<Real>::max();
  const Real tiny = std::numeric_limits<Real>::denorm_min();
  const Real third = std::sqrt(Real(1) / Real(3));
  for (const Real s : {big, Real(1), tiny, -big, -tiny}) {
    CAPTURE(s);
    const Vec3 u = unit_direction(Vec3(s, s, s));  // |v| overflows at max and underflows to 0 at denorm_min
    const Real sign = s > 0 ? Real(1) : Real(-1);
    for (int k = 0; k < 3; ++k) CHECK(u(k) == doctest::Approx(sign * third).epsilon(1e-6));
  }
  CHECK(unit_direction(Vec3(0, -tiny, 0)) == Vec3(0, -1, 0));
  CHECK(unit_direction(Vec3(big, 0, 0)) == Vec3(1, 0, 0));
}
