// test_pca.cpp — principal frames and the four object classes of generated primitives.
#include <doctest/doctest.h>

#include "slicegrasp/pca.hpp"
#include "support/precision.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {
ObjectFrame analyse(const sgtest::Cloud& c) {
  ObjectFrame f;
  REQUIRE(analyse_object(c.view(), default_gripper(), ClassifierParams{}, &f) == Status::kOk);
  return f;
}
}  // namespace

TEST_CASE("pca: eigenvalues and axes of six points in closed form") {
  // (+-a,0,0), (0,+-b,0), (0,0,+-c): covariance diag(a^2, b^2, c^2) / 3.
  const Real a = 0.09, b = 0.05, c = 0.02;
  sgtest::Cloud s;
  for (Real sg : {Real(-1), Real(1)}) {
    s.add(Vec3(sg * a, 0, 0));
    s.add(Vec3(0, sg * b, 0));
    s.add(Vec3(0, 0, sg * c));
  }
  sgtest::Rng rng(sgtest::g_seed);
  const Mat3 R = sgtest::random_rotation(rng);
  const Vec3 t(0.3, -0.1, 0.7);
  s.transform(R, t);
  const ObjectFrame f = analyse(s);
  CHECK(f.eigenvalues(0) == doctest::Approx(a * a / 3).epsilon(1e-9));
  CHECK(f.eigenvalues(1) == doctest::Approx(b * b / 3).epsilon(1e-9));
  CHECK(f.eigenvalues(2) == doctest::Approx(c * c / 3).epsilon(1e-9));
  CHECK((f.centroid - t).norm() < sgtest::tol(1e-12));
  for (int i = 0; i < 3; ++i) CHECK(std::abs(f.axes.col(i).dot(R.col(i))) == doctest::Approx(1).epsilon(sgtest::tol(1e-9)));
  CHECK(f.axes.determinant() == doctest::Approx(1).epsilon(sgtest::tol(1e-12)));
  CHECK(f.extent()(0) == doctest::Approx(2 * a).epsilon(sgtest::tol(1e-9)));
  CHECK(f.rho == doctest::Approx(a).epsilon(sgtest::tol(1e-9)));
}

TEST_CASE("pca: classes of generated primitives") {
  sgtest::Rng rng(sgtest::g_seed + 1);
  const Mat3 R = sgtest::random_rotation(rng);
  SUBCASE("long cylinder -> 1-D, e1 along its axis") {
    sgtest::Cloud c = sgtest::cylinder_surface(rng, 6000, Real(0.02), Real(0.25));
    c.transform(R, Vec3(0.1, 0.2, 0.3));
    const ObjectFrame f = analyse(c);
    CHECK(f.cls == ObjectClass::k1D);
    CHECK(std::abs(f.axes.col(0).dot(R.col(2))) > 0.999);
    CHECK(f.radius_about_e1 == doctest::Approx(0.02).epsilon(0.02));
  }
  SUBCASE("thin disc -> 2-D, e3 along its normal") {
    sgtest::Cloud c = sgtest::cylinder_surface(rng, 6000, Real(0.06), Real(0.004));
    c.transform(R, Vec3::Zero());
    const ObjectFrame f = analyse(c);
    CHECK(f.cls == ObjectClass::k2D);
    CHECK(std::abs(f.axes.col(2).dot(R.col(2))) > 0.999);
  }
  SUBCASE("phone-like plate (140 x 70 x 8 mm) -> 2-D") {
    sgtest::Cloud c = sgtest::box_surface(rng, 8000, Vec3(0.07, 0.035, 0.004));
    CHECK(analyse(c).cls == ObjectClass::k2D);
  }
  SUBCASE("large sphere -> 3-D large") {
    CHECK(analyse(sgtest::fibonacci_sphere(4000, Real(0.045))).cls == ObjectClass::k3DLarge);
  }
  SUBCASE("large cube -> 3-D large") {
    CHECK(analyse(sgtest::box_surface(rng, 6000, Vec3::Constant(0.03))).cls == ObjectClass::k3DLarge);
  }
  SUBCASE("small cube -> 3-D small (below 0.8 x 50 mm)") {
    CHECK(analyse(sgtest::box_surface(rng, 3000, Vec3::Constant(0.01))).cls == ObjectClass::k3DSmall);
  }
  SUBCASE("2:1:1 box -> 1-D, 1.5:1:1 box -> 3-D") {
    CHECK(analyse(sgtest::box_surface(rng, 6000, Vec3(0.06, 0.03, 0.03))).cls == ObjectClass::k1D);
    CHECK(analyse(sgtest::box_surface(rng, 6000, Vec3(0.045, 0.03, 0.03))).cls == ObjectClass::k3DLarge);
  }
}

TEST_CASE("pca: errors") {
  ObjectFrame f;
  const GripperModel g = default_gripper();
  CHECK(analyse_object(PointSet{}, g, ClassifierParams{}, &f) == Status::kEmptyInput);
  sgtest::Cloud same;
  for (int i = 0; i < 10; ++i) same.add(Vec3(1, 2, 3));
  CHECK(analyse_object(same.view(), g, ClassifierParams{}, &f) == Status::kDegenerate);
  sgtest::Cloud nan = same;
  nan.xyz[4] = std::numeric_limits<Real>::infinity();
  CHECK(analyse_object(nan.view(), g, ClassifierParams{}, &f) == Status::kInvalidArgument);
  ClassifierParams bad;
  bad.elongation_ratio = 1;
  CHECK(analyse_object(sgtest::fibonacci_sphere(100, 1).view(), g, bad, &f) == Status::kInvalidArgument);
  CHECK(analyse_object(same.view(), g, ClassifierParams{}, nullptr) == Status::kInvalidArgument);
  // identical points whose mean does not round exactly: the spread is rounding noise, still degenerate
  for (const int copies : {100, 2000, 100000}) {  // the mean's rounding grows with the count
    CAPTURE(copies);
    sgtest::Cloud same_inexact;
    for (int i = 0; i < copies; ++i) same_inexact.add(Vec3(Real(0.1), Real(0.7), Real(0.3)));
    CHECK(analyse_object(same_inexact.view(), g, ClassifierParams{}, &f) == Status::kDegenerate);
  }
  // a real object far from the origin is not noise: 1 mm across at 1 km (double)
  sgtest::Cloud far = sgtest::fibonacci_sphere(200, Real(0.0005));
  far.transform(Mat3::Identity(), Vec3(sizeof(Real) == 8 ? 1000 : 1, 0, 0));  // float: 1 m (its rounding at 1 km is 0.1 mm)
  CHECK(analyse_object(far.view(), g, ClassifierParams{}, &f) == Status::kOk);
  // coordinates whose squares overflow: no covariance (was kOk with eigenvalues 0 and rho = inf)
  const Real huge = std::numeric_limits<Real>::max() / 2;
  sgtest::Cloud wide;
  wide.add(Vec3(-huge, 0, 0));
  wide.add(Vec3(huge, 0, 0));
  wide.add(Vec3(0, huge, 0));
  CHECK(analyse_object(wide.view(), g, ClassifierParams{}, &f) == Status::kInvalidArgument);
  // a bad gripper (the class depends on its reach)
  GripperModel gn = g;
  gn.finger.proximal_length = std::numeric_limits<Real>::quiet_NaN();
  CHECK(analyse_object(sgtest::fibonacci_sphere(100, 1).view(), gn, ClassifierParams{}, &f) ==
        Status::kInvalidArgument);
  // normals, when given, must be finite and non-zero (they become the wrenches' normals)
  sgtest::Cloud with_n;
  for (int i = 0; i < 50; ++i) {
    const Vec3 p = Vec3(std::cos(i), std::sin(i), Real(0.1) * i).normalized();
    with_n.add(p, p);
  }
  CHECK(analyse_object(with_n.view(true), g, ClassifierParams{}, &f) == Status::kOk);
  with_n.nrm[30] = std::numeric_limits<Real>::quiet_NaN();
  CHECK(analyse_object(with_n.view(true), g, ClassifierParams{}, &f) == Status::kInvalidArgument);
  with_n.nrm[30] = with_n.nrm[31] = with_n.nrm[32] = 0;
  CHECK(analyse_object(with_n.view(true), g, ClassifierParams{}, &f) == Status::kInvalidArgument);
}
