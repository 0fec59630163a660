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
  CHECK(f.eigenvalues(0) == doctest::Approx(a * a / 3).epsilon(sgtest::tol(1e-9)));
  CHECK(f.eigenvalues(1) == doctest::Approx(b * b / 3).epsilon(sgtest::tol(1e-9)));
  CHECK(f.eigenvalues(2) == doctest::Approx(c * c / 3).epsilon(sgtest::tol(1e-9)));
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
    // On the surface of a 2:1:1 box l1 / l2 is 3.11 in closed form, close to
    // the threshold of 3, so a random sample of 6000 points fell below it at
    // some seeds (SLICEGRASP_SEED=10): exact grids on the faces instead.
    const ObjectFrame long_box = analyse(sgtest::box_grid(Vec3(0.06, 0.03, 0.03), Real(0.002)));
    CHECK(long_box.eigenvalues(0) / long_box.eigenvalues(1) == doctest::Approx(3.11).epsilon(0.01));
    CHECK(long_box.cls == ObjectClass::k1D);
    CHECK(analyse(sgtest::box_grid(Vec3(0.045, 0.03, 0.03), Real(0.002))).cls == ObjectClass::k3DLarge);
  }
}

namespace {
// The largest angle (degrees) between a frame axis and the nearest of R's
// columns (either sign): 0 when the frame is R's up to order and signs.
double misalignment_deg(const Mat3& axes, const Mat3& R) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    double best = 0;
    for (int j = 0; j < 3; ++j) best = std::max(best, static_cast<double>(std::abs(axes.col(i).dot(R.col(j)))));
    worst = std::max(worst, std::acos(std::min(1.0, best)) * 180 / 3.14159265358979323846);
  }
  return worst;
}
// Covariance of the points, computed here in two plain passes.
Mat3 cov_of(const sgtest::Cloud& c) {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < c.size(); ++i) m += Vec3(c.xyz[3 * i], c.xyz[3 * i + 1], c.xyz[3 * i + 2]);
  m /= static_cast<Real>(c.size());
  Mat3 s = Mat3::Zero();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Vec3 d = Vec3(c.xyz[3 * i], c.xyz[3 * i + 1], c.xyz[3 * i + 2]) - m;
    s += d * d.transpose();
  }
  return s / static_cast<Real>(c.size());
}
}  // namespace

TEST_CASE("pca: axes of near-equal eigenvalues are turned to a box's faces, round objects keep theirs") {
  sgtest::Rng rng(sgtest::g_seed + 7);
  ClassifierParams pca_only;
  pca_only.box_align = false;
  SUBCASE("a cube at random rotations: its faces, its true extents, 3-D small") {
    // 500 points too: the noise then splits the three eigenvalues unevenly
    // (pairs below 0.9), which a turn about one axis alone left oblique.
    for (int t = 0; t < 24; ++t) {
      CAPTURE(t);
      const Mat3 R = sgtest::random_rotation(rng);
      sgtest::Cloud c = sgtest::box_surface(rng, t % 2 == 0 ? 3000 : 500, Vec3::Constant(Real(0.013)));
      c.transform(R, Vec3(0.2, -0.1, 0.05));
      ObjectFrame f, raw;
      REQUIRE(analyse_object(c.view(), default_gripper(), ClassifierParams{}, &f) == Status::kOk);
      REQUIRE(analyse_object(c.view(), default_gripper(), pca_only, &raw) == Status::kOk);
      CHECK(f.box_aligned);
      CHECK_FALSE(raw.box_aligned);
      CHECK(misalignment_deg(f.axes, R) < 0.5);
      for (int i = 0; i < 3; ++i) CHECK(f.extent()(i) == doctest::Approx(0.026).epsilon(0.02));
      CHECK(f.axes.determinant() == doctest::Approx(1).epsilon(sgtest::tol(1e-12)));
      CHECK(f.eigenvalues == raw.eigenvalues);  // the covariance's, whatever the axes
      CHECK(f.cls == ObjectClass::k3DSmall);    // 26 mm; a random frame measures up to 45 mm
      // the columns are ordered by their variance
      const Real v0 = f.axes.col(0).dot(cov_of(c) * f.axes.col(0));
      const Real v1 = f.axes.col(1).dot(cov_of(c) * f.axes.col(1));
      const Real v2 = f.axes.col(2).dot(cov_of(c) * f.axes.col(2));
      CHECK(v0 >= v1);
      CHECK(v1 >= v2);
    }
  }
  SUBCASE("a square bar (e1 along it) and a square plate (e3 its normal): the others across the faces") {
    struct Case { Vec3 half; ObjectClass cls; int unique_axis; };
    const Case cases[] = {{Vec3(0.1, 0.01, 0.01), ObjectClass::k1D, 0}, {Vec3(0.04, 0.04, 0.003), ObjectClass::k2D, 2}};
    for (const Case& k : cases) {
      for (int t = 0; t < 6; ++t) {
        CAPTURE(k.unique_axis);
        CAPTURE(t);
        const Mat3 R = sgtest::random_rotation(rng);
        sgtest::Cloud c = sgtest::box_surface(rng, 6000, k.half);
        c.transform(R, Vec3::Zero());
        ObjectFrame f;
        REQUIRE(analyse_object(c.view(), default_gripper(), ClassifierParams{}, &f) == Status::kOk);
        CHECK(f.cls == k.cls);
        CHECK(std::abs(f.axes.col(k.unique_axis).dot(R.col(k.unique_axis))) > 0.9999);
        // Turned, or kept because the PCA axes were already within the 2 % gain
        // (about 0.6 degrees for a square cross-section).
        CHECK(misalignment_deg(f.axes, R) < (f.box_aligned ? 0.5 : 1.2));
        const int across = (k.unique_axis + 1) % 3;
        CHECK(f.extent()(across) == doctest::Approx(2 * k.half(k.unique_axis == 0 ? 1 : 0)).epsilon(0.01));
      }
    }
  }
  SUBCASE("round objects and distinct eigenvalues keep the PCA frame") {
    const Mat3 R = sgtest::random_rotation(rng);
    sgtest::Cloud sphere = sgtest::fibonacci_sphere(4000, Real(0.03));
    sphere.transform(R, Vec3::Zero());
    sgtest::Cloud cyl = sgtest::cylinder_surface(rng, 6000, Real(0.02), Real(0.2));
    cyl.transform(R, Vec3::Zero());
    sgtest::Cloud box = sgtest::box_surface(rng, 6000, Vec3(0.015, 0.01, 0.0075));  // 30 x 20 x 15 mm
    box.transform(R, Vec3::Zero());
    // Exactly flat: its e3 extent is 0, which must not make any turn look 2 % smaller.
    sgtest::Cloud disc;
    for (int i = 0; i < 2000; ++i) {
      const Real rad = Real(0.03) * std::sqrt(rng.uniform(0, 1)), phi = rng.uniform(0, Real(6.283185307179586));
      disc.add(Vec3(rad * std::cos(phi), rad * std::sin(phi), 0));
    }
    // So large that the box's volume overflows (double 1e140 m, float 1e13 m).
    sgtest::Cloud huge = sgtest::fibonacci_sphere(2000, sgtest::kRealIsFloat ? Real(1e13) : Real(1e140));
    for (const sgtest::Cloud* c : {&sphere, &cyl, &box, &disc, &huge}) {
      ObjectFrame f, raw;
      REQUIRE(analyse_object(c->view(), default_gripper(), ClassifierParams{}, &f) == Status::kOk);
      REQUIRE(analyse_object(c->view(), default_gripper(), pca_only, &raw) == Status::kOk);
      CHECK_FALSE(f.box_aligned);
      CHECK(f.axes == raw.axes);
      // the PCA frame's axes are the covariance's eigenvectors
      for (int i = 0; i < 3; ++i) {
        const Real l0 = f.eigenvalues(0);  // relative, so the huge sphere's squares do not overflow
        CHECK(((cov_of(*c) / l0) * f.axes.col(i) - (f.eigenvalues(i) / l0) * f.axes.col(i)).norm() <
              sgtest::tol(1e-9));
      }
    }
  }
  SUBCASE("bad parameters") {
    const sgtest::Cloud c = sgtest::fibonacci_sphere(100, 1);
    ObjectFrame f;
    for (const Real r : {Real(0), Real(-0.5), Real(1.01), std::numeric_limits<Real>::quiet_NaN()}) {
      ClassifierParams p;
      p.ambiguity_ratio = r;
      CHECK(analyse_object(c.view(), default_gripper(), p, &f) == Status::kInvalidArgument);
    }
    for (const Real gain : {Real(-0.01), Real(1), std::numeric_limits<Real>::quiet_NaN()}) {
      ClassifierParams p;
      p.box_align_gain = gain;
      CHECK(analyse_object(c.view(), default_gripper(), p, &f) == Status::kInvalidArgument);
    }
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
