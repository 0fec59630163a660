// test_quality.cpp — eq. (4): Q = 1/(1+d) + x, against hand values and qhull.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "slicegrasp/quality.hpp"
#include "support/precision.hpp"
#include "support/qhull_ref.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {

using Hull = Hull6<kMaxWrenchesPerGrasp, 40000>;

GraspContacts grasp_of(const std::vector<std::pair<Vec3, Vec3>>& pn) {
  GraspContacts g;
  for (const auto& [p, n] : pn) {
    Contact& c = g.contacts[g.num_contacts++];
    c.position = p;
    c.normal = n.normalized();
  }
  return g;
}

std::vector<Wrench> wrenches_of(const GraspContacts& g, const Vec3& cog, Real rho, const FrictionParams& fp) {
  std::vector<Wrench> w;
  Wrench buf[40];
  for (std::size_t i = 0; i < g.num_contacts; ++i) {
    REQUIRE(contact_wrenches(g.contacts[i].position, g.contacts[i].normal, cog, rho, fp, Span<Wrench>(buf, 40)) == Status::kOk);
    w.insert(w.end(), buf, buf + wrenches_per_contact(fp));
  }
  return w;
}

// Three contacts 120 degrees apart on the equator of a 40 mm sphere, plus poles.
GraspContacts tripod(Real lat = 0) {
  std::vector<std::pair<Vec3, Vec3>> pn;
  for (int k = 0; k < 3; ++k) {
    const Real a = 2 * sgtest::kPi * k / 3;
    const Vec3 u(std::cos(a) * std::cos(lat), std::sin(a) * std::cos(lat), std::sin(lat));
    pn.emplace_back(0.04 * u, u);
  }
  pn.emplace_back(Vec3(0, 0, 0.04), Vec3(0, 0, 1));
  return grasp_of(pn);
}

}  // namespace

TEST_CASE("quality: friction cone edges have unit length and half-angle atan(mu)") {
  FrictionParams fp;
  fp.mu = 0.7;
  fp.cone_edges = 8;
  Wrench w[8];
  const Vec3 n = Vec3(1, 2, 3).normalized(), p(0.01, 0.02, 0.03), cog(0.001, 0, 0);
  REQUIRE(contact_wrenches(p, n, cog, 0.05, fp, Span<Wrench>(w, 8)) == Status::kOk);
  for (const Wrench& e : w) {
    const Vec3 f = e.head<3>();
    CHECK(f.norm() == doctest::Approx(1).epsilon(1e-12));
    CHECK(std::acos(f.dot(-n)) == doctest::Approx(std::atan(0.7)).epsilon(sgtest::tol(1e-12)));
    CHECK((e.tail<3>() - (p - cog).cross(f) / 0.05).norm() < sgtest::tol(1e-14));
    CHECK(e.tail<3>().norm() <= f.norm() * (p - cog).norm() / 0.05 + 1e-15);
  }
  Wrench few[7];
  CHECK(contact_wrenches(p, n, cog, 0.05, fp, Span<Wrench>(few, 7)) == Status::kCapacityExceeded);
  CHECK(contact_wrenches(p, Vec3::Zero(), cog, 0.05, fp, Span<Wrench>(w, 8)) == Status::kInvalidArgument);
  CHECK(contact_wrenches(p, n, cog, 0, fp, Span<Wrench>(w, 8)) == Status::kInvalidArgument);
  // A normal of any finite length gives the unit normal's wrenches (|n| of 1e300 overflowed: NaN wrenches)
  Wrench w_big[8];
  REQUIRE(contact_wrenches(p, n * Real(1e30), cog, 0.05, fp, Span<Wrench>(w_big, 8)) == Status::kOk);
  for (int j = 0; j < 8; ++j) CHECK((w_big[j] - w[j]).norm() < sgtest::tol(1e-14));
  // mu above kMaxFriction (1 + mu^2 overflowed: zero cone edges, kOk)
  FrictionParams slick = fp;
  slick.mu = kMaxFriction * 2;
  CHECK(contact_wrenches(p, n, cog, 0.05, slick, Span<Wrench>(w, 8)) == Status::kInvalidArgument);
  slick.mu = kMaxFriction;
  REQUIRE(contact_wrenches(p, n, cog, 0.05, slick, Span<Wrench>(w, 8)) == Status::kOk);
  for (const Wrench& e : w) CHECK(e.head<3>().norm() == doctest::Approx(1).epsilon(sgtest::tol(1e-12)));
  // More edges than the configured cone (kMaxConeEdges) would overrun the planner's buffers.
  Wrench many[kMaxConeEdges + 1];
  fp.cone_edges = static_cast<std::uint32_t>(kMaxConeEdges);
  CHECK(contact_wrenches(p, n, cog, 0.05, fp, Span<Wrench>(many, kMaxConeEdges)) == Status::kOk);
  fp.cone_edges = static_cast<std::uint32_t>(kMaxConeEdges + 1);
  CHECK(contact_wrenches(p, n, cog, 0.05, fp, Span<Wrench>(many, kMaxConeEdges + 1)) == Status::kInvalidArgument);
}

TEST_CASE("quality: Q = 1/(1+d) + epsilon with d and epsilon computed independently") {
  auto hull = std::make_unique<Hull>();
  std::vector<Wrench> scratch(kMaxWrenchesPerGrasp);
  const GraspContacts g = tripod();
  QualityParams qp;
  GraspQuality q;
  const Vec3 cog(0.002, -0.001, 0.0);
  REQUIRE(evaluate_grasp(g, cog, 0.042, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kOk);
  // Grasp centre: centroid of the four contacts = (0, 0, 0.01) by symmetry.
  CHECK((q.grasp_centre - Vec3(0, 0, 0.01)).norm() < sgtest::tol(1e-15, 0.1));  // m
  const Real d = (Vec3(0, 0, 0.01) - cog).norm() / 0.042;
  CHECK(q.d == doctest::Approx(d).epsilon(1e-14));
  const sgtest::QhullAnswer ref = sgtest::qhull_wrench_hull(wrenches_of(g, cog, 0.042, qp.friction));
  REQUIRE(ref.ok);
  REQUIRE(ref.force_closure);
  CHECK(q.force_closure);
  CHECK(q.epsilon == doctest::Approx(ref.min_distance).epsilon(sgtest::tol(1e-9)));
  CHECK(q.q == doctest::Approx(1 / (1 + d) + ref.min_distance).epsilon(sgtest::tol(1e-9)));
  CHECK(q.found == (ref.min_distance >= qp.epsilon_threshold));
  CHECK_FALSE(q.volume_valid);

  SUBCASE("volume metric: x = v / (4 pi^3 / 3)") {
    qp.metric = QualityMetric::kVolume;
    REQUIRE(evaluate_grasp(g, cog, 0.042, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kOk);
    CHECK(q.volume_valid);
    CHECK(q.volume == doctest::Approx(ref.volume).epsilon(sgtest::tol(1e-9)));
    CHECK(kWrenchVolumeRef == doctest::Approx(4 * std::pow(sgtest::kPi, 3) / 3).epsilon(sgtest::tol(1e-15)));
    CHECK(q.q == doctest::Approx(1 / (1 + d) + ref.volume / kWrenchVolumeRef).epsilon(sgtest::tol(1e-9)));
  }
}

TEST_CASE("quality: the same grasp far from the centre of gravity scores lower") {
  auto hull = std::make_unique<Hull>();
  std::vector<Wrench> scratch(kMaxWrenchesPerGrasp);
  const GraspContacts g = tripod();
  QualityParams qp;
  GraspQuality centred, offset;
  REQUIRE(evaluate_grasp(g, Vec3(0, 0, 0.01), 0.06, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &centred) == Status::kOk);
  REQUIRE(evaluate_grasp(g, Vec3(0.03, 0, 0.01), 0.06, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &offset) == Status::kOk);
  CHECK(centred.d == doctest::Approx(0).epsilon(sgtest::tol(1e-12)));
  CHECK(offset.d == doctest::Approx(0.5));
  CHECK(offset.q < centred.q);
}

TEST_CASE("quality: wrenches and d beyond the type are refused; a far grasp that fits is scored as the near one") {
  const Real M = std::numeric_limits<Real>::max();
  Wrench w[kMaxConeEdges + 2];
  const Span<Wrench> out(w, kMaxConeEdges + 2);
  FrictionParams fp;
  FrictionParams soft;
  soft.model = ContactModel::kSoftFinger;
  soft.mu = Real(4);
  w[0].setConstant(7);
  // Finite inputs whose wrenches are not (each gave kOk with inf or NaN before):
  // |position - cog| = 1.5 M; 1 / rho for the smallest subnormal rho; gamma = mu M / 2 = 2 M.
  CHECK(contact_wrenches(Vec3(M * Real(0.75), 0, 0), Vec3::UnitX(), Vec3(-M * Real(0.75), 0, 0), 1, fp, out) ==
        Status::kInvalidArgument);
  CHECK(contact_wrenches(Vec3(Real(0.04), 0, 0), Vec3::UnitX(), Vec3::Zero(), std::numeric_limits<Real>::denorm_min(),
                         fp, out) == Status::kInvalidArgument);
  soft.torsion_radius = M / 2;
  CHECK(valid_friction(soft));
  CHECK(contact_wrenches(Vec3(Real(0.04), 0, 0), Vec3::UnitX(), Vec3::Zero(), 1, soft, out) == Status::kInvalidArgument);
  CHECK(w[0] == Wrench::Constant(7));  // untouched
  // Just inside: gamma = M / 8 over rho = M is 1/8, the torsion edges' torque along n_in.
  soft.torsion_radius = M / 32;
  REQUIRE(contact_wrenches(Vec3::Zero(), Vec3::UnitX(), Vec3::Zero(), M, soft, out) == Status::kOk);
  CHECK(w[soft.cone_edges].tail<3>().isApprox(Vec3(Real(-0.125), 0, 0)));
  CHECK(w[soft.cone_edges + 1].tail<3>().isApprox(Vec3(Real(0.125), 0, 0)));

  auto hull = std::make_unique<Hull>();
  std::vector<Wrench> scratch(kMaxWrenchesPerGrasp);
  const Span<Wrench> sw(scratch.data(), scratch.size());
  QualityParams qp;
  // The tripod grasp scaled by s, with cog (-s, 0, 0) and rho 2 s, is the same
  // grasp at every s: the wrenches do not change, and d = |(1, 0, 0.01)| / 2.
  // At s = 4 sqrt(max) the squares in norm() overflowed and d was inf.
  const auto scaled = [](Real s) {
    GraspContacts g = tripod();
    for (std::size_t i = 0; i < g.num_contacts; ++i) g.contacts[i].position *= s;
    return g;
  };
  const Real far = 4 * std::sqrt(M);
  GraspQuality near_q, far_q;
  REQUIRE(evaluate_grasp(scaled(1), Vec3(-1, 0, 0), 2, qp, *hull, sw, &near_q) == Status::kOk);
  REQUIRE(evaluate_grasp(scaled(far), Vec3(-far, 0, 0), 2 * far, qp, *hull, sw, &far_q) == Status::kOk);
  const double d_closed = std::sqrt(1.0 + 1e-4) / 2;
  CHECK(near_q.d == doctest::Approx(d_closed).epsilon(sgtest::tol(1e-12)));
  CHECK(far_q.d == doctest::Approx(d_closed).epsilon(sgtest::tol(1e-12)));
  CHECK(far_q.epsilon == doctest::Approx(near_q.epsilon).epsilon(sgtest::tol(1e-9)));
  CHECK(far_q.found == near_q.found);
  // Two contacts at x0 = 0.75 M and x0 + M / 2^22 (their sum overflows, their mean fits),
  // cog at the first, rho = M / 2^22: the centre is their mean, d = (M / 2^23) / rho = 0.5.
  // Before, the sum's overflow gave d = inf with kOk.
  const Real x0 = M * Real(0.75), step = M / Real(1 << 22);
  const GraspContacts huge = grasp_of({{Vec3(x0, 0, 0), Vec3::UnitX()}, {Vec3(x0 + step, 0, 0), -Vec3::UnitX()}});
  GraspQuality q;
  REQUIRE(evaluate_grasp(huge, Vec3(x0, 0, 0), step, qp, *hull, sw, &q) == Status::kOk);
  CHECK(q.grasp_centre.allFinite());
  CHECK(q.grasp_centre.x() == doctest::Approx(x0 + step / 2).epsilon(sgtest::tol(1e-12)));
  CHECK(q.d == doctest::Approx(0.5).epsilon(sgtest::tol(1e-6)));
}

TEST_CASE("quality: two point contacts give epsilon 0; soft fingers give more") {
  auto hull = std::make_unique<Hull>();
  std::vector<Wrench> scratch(kMaxWrenchesPerGrasp);
  const GraspContacts pinch = grasp_of({{Vec3(0.02, 0, 0), Vec3(1, 0, 0)}, {Vec3(-0.02, 0, 0), Vec3(-1, 0, 0)}});
  QualityParams qp;
  GraspQuality q;
  REQUIRE(evaluate_grasp(pinch, Vec3::Zero(), 0.02, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kOk);
  CHECK_FALSE(q.force_closure);
  CHECK(q.epsilon == 0);
  CHECK_FALSE(q.found);
  CHECK(q.q == doctest::Approx(1));  // d = 0, x = 0
  qp.friction.model = ContactModel::kSoftFinger;
  REQUIRE(evaluate_grasp(pinch, Vec3::Zero(), 0.02, qp, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kOk);
  CHECK(q.force_closure);
  CHECK(q.epsilon > 0);
  CHECK(q.wrenches == 20);
}

TEST_CASE("quality: errors") {
  auto hull = std::make_unique<Hull>();
  std::vector<Wrench> scratch(10);
  GraspQuality q;
  CHECK(evaluate_grasp(tripod(), Vec3::Zero(), 0.04, QualityParams{}, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kCapacityExceeded);
  CHECK(evaluate_grasp(tripod(), Vec3::Zero(), -1, QualityParams{}, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kInvalidArgument);
  auto tiny = std::make_unique<Hull6<kMaxWrenchesPerGrasp, 20>>();
  std::vector<Wrench> big(kMaxWrenchesPerGrasp);
  CHECK(evaluate_grasp(tripod(), Vec3::Zero(), 0.04, QualityParams{}, *tiny, Span<Wrench>(big.data(), big.size()), &q) == Status::kCapacityExceeded);
  // a count above the contacts array (it is a uint8_t: up to 255) is refused, not read past the array
  GraspContacts over = tripod();
  over.num_contacts = static_cast<std::uint8_t>(kMaxContactsPerGrasp + 1);
  CHECK(evaluate_grasp(over, Vec3::Zero(), 0.04, QualityParams{}, *hull, Span<Wrench>(big.data(), big.size()), &q) == Status::kInvalidArgument);
  // enum values no enumerator names (a value read from a file or over a bus): refused, not taken for epsilon
  QualityParams bad_metric;
  bad_metric.metric = static_cast<QualityMetric>(2);
  CHECK(evaluate_grasp(tripod(), Vec3::Zero(), 0.04, bad_metric, *hull, Span<Wrench>(big.data(), big.size()), &q) == Status::kInvalidArgument);
  QualityParams bad_model;
  bad_model.friction.model = static_cast<ContactModel>(7);
  CHECK(evaluate_grasp(tripod(), Vec3::Zero(), 0.04, bad_model, *hull, Span<Wrench>(big.data(), big.size()), &q) == Status::kInvalidArgument);
  Wrench w[8];
  CHECK(contact_wrenches(Vec3::Zero(), Vec3::UnitZ(), Vec3::Zero(), 0.04, bad_model.friction, Span<Wrench>(w, 8)) ==
        Status::kInvalidArgument);
  // Friction is checked whatever the grasp: with no contact, contact_wrenches()
  // never ran and a NaN mu or 0 cone edges gave kOk.
  GraspContacts none;
  REQUIRE(evaluate_grasp(none, Vec3::Zero(), 0.04, QualityParams{}, *hull, Span<Wrench>(big.data(), big.size()), &q) ==
          Status::kOk);
  QualityParams nan_mu;
  nan_mu.friction.mu = std::numeric_limits<Real>::quiet_NaN();
  QualityParams no_edges;
  no_edges.friction.cone_edges = 0;
  QualityParams neg_torsion;
  neg_torsion.friction.torsion_radius = Real(-0.001);
  for (const QualityParams& p : {nan_mu, no_edges, neg_torsion, bad_model, bad_metric}) {
    CHECK_FALSE(valid_quality(p));
    CHECK(evaluate_grasp(none, Vec3::Zero(), 0.04, p, *hull, Span<Wrench>(big.data(), big.size()), &q) ==
          Status::kInvalidArgument);
  }
  CHECK(valid_quality(QualityParams{}));
  CHECK_FALSE(valid_friction(nan_mu.friction));
  FrictionParams edge;  // the limits themselves are allowed
  edge.mu = kMaxFriction;
  edge.cone_edges = static_cast<std::uint32_t>(kMaxConeEdges);
  edge.torsion_radius = 0;
  edge.model = ContactModel::kSoftFinger;
  CHECK(valid_friction(edge));
  edge.cone_edges = static_cast<std::uint32_t>(kMaxConeEdges + 1);
  CHECK_FALSE(valid_friction(edge));
}
