// test_complete.cpp — the core's box completion (slicegrasp/complete.hpp) on
// single views generated from a known box: the fitted frame and planes, and
// every written point, against that box.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "slicegrasp/complete.hpp"
#include "support/precision.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {

// A box of half extents h, turned by R about the origin and moved to c.
struct TrueBox {
  Vec3 h;
  Mat3 R;  // box frame -> cloud frame (columns: the box's axes)
  Vec3 c;
  Vec3 to_box(const Vec3& p) const { return R.transpose() * (p - c); }
  // Face j = 2k + side is seen from eye when eye lies in front of its plane.
  bool seen(int j, const Vec3& eye) const {
    const int k = j / 2;
    const Real s = j % 2 ? Real(1) : Real(-1);
    return s * to_box(eye)[k] > h[k];
  }
};

// One noise-free view: points uniform on the faces seen from eye (a convex
// box hides nothing of a face it faces), their normals the faces' outward
// normals (which point toward the eye), `per_m2` points per square metre;
// `noise` moves each point along its normal by up to that much.
sgtest::Cloud one_view(sgtest::Rng& rng, const TrueBox& b, const Vec3& eye, Real per_m2, Real noise = 0,
                       bool all_faces = false) {
  sgtest::Cloud cl;
  for (int j = 0; j < 6; ++j) {
    if (!all_faces && !b.seen(j, eye)) continue;
    const int k = j / 2, u = (k + 1) % 3, w = (k + 2) % 3;
    const Real s = j % 2 ? Real(1) : Real(-1);
    const auto count = static_cast<std::size_t>(per_m2 * 4 * b.h[u] * b.h[w]);
    for (std::size_t i = 0; i < count; ++i) {
      Vec3 q;
      q[k] = s * b.h[k] + rng.uniform(-noise, noise);
      q[u] = rng.uniform(-b.h[u], b.h[u]);
      q[w] = rng.uniform(-b.h[w], b.h[w]);
      Vec3 m = Vec3::Zero();
      m[k] = s;
      cl.add(b.R * q + b.c, b.R * m);
    }
  }
  return cl;
}

// The true box's face (j = 2k + side) that the fitted box's face j lies on.
int true_face(const BoxCompletion& box, const TrueBox& b, int j) {
  const Vec3 outward = (j % 2 ? Real(1) : Real(-1)) * Vec3(box.axes.row(j / 2).transpose());
  const Vec3 m = b.R.transpose() * outward;
  int k = 0;
  m.cwiseAbs().maxCoeff(&k);
  return 2 * k + (m[k] > 0 ? 1 : 0);
}

// The distance from a box-frame point to the box's surface.
Real surface_distance(const Vec3& q, const Vec3& h) {
  const Vec3 d = q.cwiseAbs() - h;  // > 0 outside along that axis
  if ((d.array() <= 0).all()) return -d.maxCoeff();
  return d.cwiseMax(Vec3::Zero()).norm();
}

struct Analysis {
  Status status;
  BoxCompletion box;
};

template <std::size_t MaxPoints, std::size_t MaxSample>
Analysis analyse(const sgtest::Cloud& cl, const Vec3& eye, BoxCompletionStorage<MaxPoints, MaxSample>& st,
                 const BoxCompletionParams& p = {}) {
  Analysis a;
  a.status = analyse_box_scan(cl.view(true), eye, p, st.workspace(), &a.box);
  return a;
}

BoxCompletionStorage<40000, 20000> g_storage;
BoxCompletionStorage<40000, 500> g_small_sample;

}  // namespace

TEST_CASE("box completion: corner views of turned boxes: frame, planes and every added point against the box") {
  sgtest::Rng rng(sgtest::g_seed + 71);
  for (int trial = 0; trial < 6; ++trial) {
    TrueBox b{Vec3(rng.uniform(0.015, 0.05), rng.uniform(0.015, 0.05), rng.uniform(0.015, 0.05)),
              sgtest::random_rotation(rng), Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.3)};
    // From a corner: the eye beyond three faces at once, 0.4 m away.
    const Vec3 dir_box(trial & 1 ? 1 : -1, trial & 2 ? 1 : -1, trial & 4 ? 0.8 : -0.6);
    const Vec3 eye = b.c + b.R * dir_box.normalized() * Real(0.4);
    const sgtest::Cloud cl = one_view(rng, b, eye, Real(1e6), trial % 2 ? Real(0.3e-3) : Real(0));
    CAPTURE(trial);
    CAPTURE(cl.size());
    for (const bool small_sample : {false, true}) {
      CAPTURE(small_sample);
      const Analysis a = small_sample ? analyse(cl, eye, g_small_sample) : analyse(cl, eye, g_storage);
      REQUIRE(a.status == Status::kOk);
      const BoxCompletion& box = a.box;
      REQUIRE(box.verdict == BoxVerdict::kComplete);
      CHECK(box.box_like);
      CHECK(box.faces_added == 3);
      CHECK(box.normal_fraction == doctest::Approx(1));
      CHECK(box.surface_fraction == doctest::Approx(1));
      // Each fitted axis is a true axis (either sign) within 0.2 degrees; the
      // fitted extent along it is the true box's within 1.5 mm.
      const Mat3 A = box.axes;  // rows
      CHECK((A * A.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() < sgtest::tol(1e-9));
      CHECK(A.determinant() > 0);
      for (int r = 0; r < 3; ++r) {
        int k = 0;
        const Real c = (A.row(r) * b.R).cwiseAbs().maxCoeff(&k);
        CHECK(c > std::cos(Real(0.2) * sgtest::kPi / 180));
        CHECK(std::abs((box.hi[r] - box.lo[r]) - 2 * b.h[k]) < Real(1.5e-3));
      }
      // The written points: on the true box's surface, on faces the eye does
      // not see, with those faces' outward normals.
      REQUIRE(box.points_to_add > 100);
      std::vector<Real> xyz(3 * box.points_to_add), nrm(3 * box.points_to_add);
      REQUIRE(write_box_faces(box, xyz.data(), nrm.data(), box.points_to_add) == Status::kOk);
      Real worst = 0;
      std::size_t on_hidden = 0, normal_ok = 0;
      for (std::size_t i = 0; i < box.points_to_add; ++i) {
        const Vec3 q = b.to_box(Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
        const Vec3 m = b.R.transpose() * Vec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
        worst = std::max(worst, surface_distance(q, b.h));
        int k = 0;
        m.cwiseAbs().maxCoeff(&k);
        const int j = 2 * k + (m[k] > 0 ? 1 : 0);
        on_hidden += !b.seen(j, eye) ? 1u : 0u;
        normal_ok += std::abs(m.norm() - 1) < sgtest::tol(1e-9) && std::abs(m[k]) > std::cos(Real(0.2) * sgtest::kPi / 180)
                         ? 1u
                         : 0u;
      }
      MESSAGE("trial " << trial << std::string(small_sample ? " (500-point sample)" : "") << ": " << cl.size() << " points, +"
                       << box.points_to_add << " at " << box.spacing * 1000 << " mm; worst distance "
                       << worst * 1000 << " mm");
      CHECK(worst < Real(1.5e-3));
      CHECK(on_hidden == box.points_to_add);
      CHECK(normal_ok == box.points_to_add);
      // The count is the documented grid: (round(a / s) + 1) x (round(b / s) + 1) per face.
      std::size_t expect = 0;
      for (int j = 0; j < 6; ++j) {
        if (!(box.hidden & (1u << j))) continue;
        const int k = j / 2;
        const Vec3 size = box.hi - box.lo;
        const auto g = [&](Real e) { return static_cast<std::size_t>(std::max(Real(1), std::round(e / box.spacing))) + 1; };
        expect += g(size[(k + 1) % 3]) * g(size[(k + 2) % 3]);
      }
      CHECK(box.points_to_add == expect);
    }
  }
}

TEST_CASE("box completion: a view in a map frame, 5,000 km from the origin, completes as it does at the origin") {
  // UTM northings are some 5,200 km; the analysis works relative to the
  // cloud's first point, so the offset cancels before any square is taken.
  // Real = float keeps 24 bits: there a 1.5 km offset (0.12 mm coarse).
  sgtest::Rng rng(sgtest::g_seed + 75);
  const TrueBox b{Vec3(0.03, 0.02, 0.05), sgtest::random_rotation(rng), Vec3(0.02, -0.03, 0.3)};
  const Vec3 eye = b.c + b.R * Vec3(1, -1, 0.8).normalized() * Real(0.4);
  const sgtest::Cloud cl = one_view(rng, b, eye, Real(1e6), Real(0.3e-3));
  const Vec3 t = sgtest::kRealIsFloat ? Vec3(1500, -800, 300) : Vec3(340000, 5200000, 120);
  sgtest::Cloud moved = cl;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    for (int k = 0; k < 3; ++k) moved.xyz[3 * i + static_cast<std::size_t>(k)] += t[k];
  }
  const Analysis at_origin = analyse(cl, eye, g_storage);
  const Analysis in_map = analyse(moved, Vec3(eye + t), g_storage);
  REQUIRE(at_origin.status == Status::kOk);
  REQUIRE(in_map.status == Status::kOk);
  REQUIRE(at_origin.box.verdict == BoxVerdict::kComplete);
  REQUIRE(in_map.box.verdict == BoxVerdict::kComplete);
  CHECK(in_map.box.hidden == at_origin.box.hidden);
  REQUIRE(in_map.box.points_to_add == at_origin.box.points_to_add);
  const double tol_m = sgtest::tol_float(1e-6, 1e-3);
  for (int r = 0; r < 3; ++r) {
    CHECK(std::abs(in_map.box.axes.row(r).dot(at_origin.box.axes.row(r))) > 1 - 1e-6);
    CHECK(std::abs((in_map.box.hi[r] - in_map.box.lo[r]) - (at_origin.box.hi[r] - at_origin.box.lo[r])) < tol_m);
  }
  // The written faces, moved back, are those written at the origin.
  const std::size_t m = at_origin.box.points_to_add;
  std::vector<Real> xyz0(3 * m), nrm0(3 * m), xyz1(3 * m), nrm1(3 * m);
  REQUIRE(write_box_faces(at_origin.box, xyz0.data(), nrm0.data(), m) == Status::kOk);
  REQUIRE(write_box_faces(in_map.box, xyz1.data(), nrm1.data(), m) == Status::kOk);
  double worst = 0;
  for (std::size_t i = 0; i < m; ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = 3 * i + static_cast<std::size_t>(k);
      worst = std::max(worst, std::abs(static_cast<double>(xyz1[c]) - static_cast<double>(t[k]) - static_cast<double>(xyz0[c])));
    }
  }
  MESSAGE("offset " << t.transpose() << " m: worst written-point difference " << worst * 1e3 << " mm");
  CHECK(worst < tol_m);
}

TEST_CASE("box completion: what is left as seen, and why") {
  sgtest::Rng rng(sgtest::g_seed + 72);
  const TrueBox b{Vec3(0.03, 0.02, 0.05), Mat3::Identity(), Vec3(0, 0, 0.3)};
  const Vec3 corner_eye = b.c + Vec3(0.25, 0.2, 0.2);

  SUBCASE("a sphere's view is not a box") {
    sgtest::Cloud sphere;
    const sgtest::Cloud all = sgtest::fibonacci_sphere(6000, Real(0.04), b.c);
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Vec3 m = (all.point(i) - b.c).normalized();
      if (m.dot(corner_eye - all.point(i)) > 0) sphere.add(all.point(i), m);
    }
    const Analysis a = analyse(sphere, corner_eye, g_storage);
    REQUIRE(a.status == Status::kOk);
    CHECK(a.box.verdict == BoxVerdict::kNotBox);
    CHECK_FALSE(a.box.box_like);
    CHECK(a.box.normal_fraction < Real(0.7));
  }
  SUBCASE("fewer than kBoxMinPoints points are not tested") {
    sgtest::Cloud few = one_view(rng, b, corner_eye, Real(1e6));
    few.xyz.resize(3 * (kBoxMinPoints - 1));
    few.nrm.resize(3 * (kBoxMinPoints - 1));
    const Analysis a = analyse(few, corner_eye, g_storage);
    REQUIRE(a.status == Status::kOk);
    CHECK(a.box.verdict == BoxVerdict::kTooFewPoints);
  }
  SUBCASE("face-on: no depth is seen") {
    const Vec3 eye = b.c + Vec3(0, 0, 0.4);  // sees only the +z face
    const Analysis a = analyse(one_view(rng, b, eye, Real(1e6)), eye, g_storage);
    REQUIRE(a.status == Status::kOk);
    CHECK(a.box.verdict == BoxVerdict::kNoHiddenFace);
    CHECK(a.box.box_like);
    CHECK(a.box.no_depth != 0);
    CHECK(a.box.hidden == 0);
  }
  SUBCASE("every face sampled: not one view") {
    const Analysis a = analyse(one_view(rng, b, corner_eye, Real(1e6), 0, true), corner_eye, g_storage);
    REQUIRE(a.status == Status::kOk);
    CHECK(a.box.verdict == BoxVerdict::kNotOneView);
    // The occupied faces are the three the corner eye does not see.
    int occupied = 0;
    for (int j = 0; j < 6; ++j) {
      if (!(a.box.occupied & (1u << j))) continue;
      ++occupied;
      CHECK_FALSE(b.seen(true_face(a.box, b, j), corner_eye));
    }
    CHECK(occupied == 3);
  }
  SUBCASE("an L-shaped prism leaves a corner empty") {
    // Two boxes side by side, the second half as deep: the top face is an L,
    // its notch at +x +y.
    sgtest::Cloud l;
    const TrueBox tall{Vec3(0.02, 0.04, 0.05), Mat3::Identity(), Vec3(-0.02, 0, 0.3)};
    const TrueBox low{Vec3(0.02, 0.02, 0.05), Mat3::Identity(), Vec3(0.02, -0.02, 0.3)};
    const Vec3 eye(-0.15, -0.25, 0.7);  // the notch walls face away from it
    for (const sgtest::Cloud& part : {one_view(rng, tall, eye, Real(1e6)), one_view(rng, low, eye, Real(1e6))}) {
      for (std::size_t i = 0; i < part.size(); ++i) {
        const Vec3 p = part.point(i);
        // drop the faces where the two meet (x = 0, inside the L)
        if (std::abs(p.x()) < Real(1e-9)) continue;
        l.add(p, Vec3(part.nrm[3 * i], part.nrm[3 * i + 1], part.nrm[3 * i + 2]));
      }
    }
    const Analysis a = analyse(l, eye, g_storage);
    REQUIRE(a.status == Status::kOk);
    CAPTURE(static_cast<int>(a.box.verdict));
    CHECK(a.box.verdict == BoxVerdict::kCornerEmpty);
    CHECK(a.box.corner_face >= 0);
    CHECK(a.box.corner_ratio < Real(0.25));
  }
}

TEST_CASE("box completion: errors name the problem and write nothing") {
  sgtest::Rng rng(sgtest::g_seed + 73);
  const TrueBox b{Vec3(0.03, 0.02, 0.05), Mat3::Identity(), Vec3(0, 0, 0.3)};
  const Vec3 eye = b.c + Vec3(0.25, 0.2, 0.2);
  sgtest::Cloud cl = one_view(rng, b, eye, Real(1e6));
  BoxCompletion box;

  BoxCompletionParams bad;
  for (const Real v : {Real(0), Real(45), std::numeric_limits<Real>::quiet_NaN()}) {
    bad = {};
    bad.angle_tol_deg = v;
    CHECK(analyse_box_scan(cl.view(true), eye, bad, g_storage.workspace(), &box) == Status::kInvalidArgument);
  }
  bad = {};
  bad.surface_tol = std::numeric_limits<Real>::infinity();
  CHECK(analyse_box_scan(cl.view(true), eye, bad, g_storage.workspace(), &box) == Status::kInvalidArgument);
  bad = {};
  bad.min_surface_fraction = Real(1.5);
  CHECK(analyse_box_scan(cl.view(true), eye, bad, g_storage.workspace(), &box) == Status::kInvalidArgument);
  CHECK(analyse_box_scan(cl.view(false), eye, {}, g_storage.workspace(), &box) == Status::kInvalidArgument);
  CHECK(analyse_box_scan(cl.view(true), Vec3(0, std::numeric_limits<Real>::infinity(), 0), {}, g_storage.workspace(),
                         &box) == Status::kInvalidArgument);
  CHECK(analyse_box_scan(cl.view(true), eye, {}, g_storage.workspace(), nullptr) == Status::kInvalidArgument);

  // A workspace smaller than the cloud, or a sample below kBoxMinPoints.
  BoxCompletionWorkspace ws = g_storage.workspace();
  ws.values.size = cl.size() - 1;
  CHECK(analyse_box_scan(cl.view(true), eye, {}, ws, &box) == Status::kCapacityExceeded);
  ws = g_storage.workspace();
  ws.sample_points.size = ws.sample_normals.size = kBoxMinPoints - 1;
  CHECK(analyse_box_scan(cl.view(true), eye, {}, ws, &box) == Status::kCapacityExceeded);
  ws = g_storage.workspace();
  ws.sample_normals.size -= 1;
  CHECK(analyse_box_scan(cl.view(true), eye, {}, ws, &box) == Status::kInvalidArgument);

  // A non-finite point or normal.
  sgtest::Cloud nan_point = cl;
  nan_point.xyz[3 * 17 + 1] = std::numeric_limits<Real>::quiet_NaN();
  CHECK(analyse_box_scan(nan_point.view(true), eye, {}, g_storage.workspace(), &box) == Status::kInvalidArgument);
  sgtest::Cloud inf_normal = cl;
  inf_normal.nrm[3 * 5] = std::numeric_limits<Real>::infinity();
  CHECK(analyse_box_scan(inf_normal.view(true), eye, {}, g_storage.workspace(), &box) == Status::kInvalidArgument);

  // A point or the viewpoint beyond kBoxMaxExtent of the first point along
  // an axis, where the fits' sums of squares could overflow (the largest
  // finite Real: to inf); the bound itself is accepted.
  const Real first_z = cl.xyz[2];
  for (const Real v : {first_z + Real(2) * kBoxMaxExtent, -std::numeric_limits<Real>::max()}) {
    sgtest::Cloud far_point = cl;
    far_point.xyz[3 * 23 + 2] = v;
    CHECK(analyse_box_scan(far_point.view(true), eye, {}, g_storage.workspace(), &box) == Status::kInvalidArgument);
    CHECK(analyse_box_scan(cl.view(true), Vec3(cl.xyz[0], cl.xyz[1], v), {}, g_storage.workspace(), &box) ==
          Status::kInvalidArgument);
  }
  sgtest::Cloud at_bound = cl;
  at_bound.xyz[3 * 23 + 2] = first_z + kBoxMaxExtent;
  CHECK(analyse_box_scan(at_bound.view(true), eye, {}, g_storage.workspace(), &box) == Status::kOk);

  // Writing: a buffer one point short is refused and left as it was.
  REQUIRE(analyse_box_scan(cl.view(true), eye, {}, g_storage.workspace(), &box) == Status::kOk);
  REQUIRE(box.verdict == BoxVerdict::kComplete);
  std::vector<Real> xyz(3 * box.points_to_add, Real(7)), nrm(3 * box.points_to_add, Real(7));
  CHECK(write_box_faces(box, xyz.data(), nrm.data(), box.points_to_add - 1) == Status::kCapacityExceeded);
  CHECK(std::all_of(xyz.begin(), xyz.end(), [](Real v) { return v == Real(7); }));
  CHECK(std::all_of(nrm.begin(), nrm.end(), [](Real v) { return v == Real(7); }));
  CHECK(write_box_faces(box, nullptr, nrm.data(), box.points_to_add) == Status::kInvalidArgument);
  BoxCompletion not_complete = box;
  not_complete.verdict = BoxVerdict::kNoHiddenFace;
  CHECK(write_box_faces(not_complete, xyz.data(), nrm.data(), box.points_to_add) == Status::kInvalidArgument);
  CHECK(std::string(to_string(BoxVerdict::kCornerEmpty)) == "a corner empty");
}
