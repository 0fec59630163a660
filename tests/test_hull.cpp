// test_hull.cpp — the 6-D hull against closed forms and against qhull.
#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <memory>
#include <vector>

#include "slicegrasp/hull6.hpp"
#include "support/precision.hpp"
#include "support/qhull_ref.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {

using Hull = Hull6<200, 40000>;

// The 5-D area of a computed hull's surface: its live facets' simplices, on
// the input points (a 5-simplex's volume is sqrt(det(E^T E)) / 5!).
double hull_surface(const HullBase& h, const std::vector<Wrench>& w) {
  double area = 0;
  for (std::size_t i = 0; i < h.facet_slots_used(); ++i) {
    const HullFacet& f = h.facet(i);
    if (!f.alive) continue;
    Eigen::Matrix<double, 6, 5> e;
    for (int k = 1; k < 6; ++k) e.col(k - 1) = (w[f.vertex[k]] - w[f.vertex[0]]).cast<double>();
    area += std::sqrt(std::max(0.0, (e.transpose() * e).determinant())) / 120;
  }
  return area;
}

HullResult hull_of(Hull& h, const std::vector<Wrench>& w, Status want = Status::kOk) {
  HullResult r;
  REQUIRE(h.compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r) == want);
  return r;
}

// Wrenches of random contacts on a sphere of radius `rad` about the origin (the CoG).
std::vector<Wrench> random_grasp(sgtest::Rng& rng, int contacts, const FrictionParams& fp, int kind) {
  std::vector<Wrench> w;
  const Real rad = 0.04;
  Vec3 plane_n = rng.unit();
  for (int c = 0; c < contacts; ++c) {
    Vec3 u = rng.unit();
    Vec3 pos = rad * u, nrm = u;
    if (kind == 1) {  // all contacts on one plane with one normal (a flat patch)
      const Vec3 t = plane_n.unitOrthogonal(), s = plane_n.cross(t);
      pos = rad * plane_n + rng.uniform(-0.02, 0.02) * t + rng.uniform(-0.02, 0.02) * s;
      nrm = plane_n;
    } else if (kind == 2) {  // perturbed normals (non-convex shapes, noisy clouds)
      nrm = (u + 0.3 * rng.unit()).normalized();
    }
    Wrench buf[40];
    REQUIRE(contact_wrenches(pos, nrm, Vec3::Zero(), rad, fp, Span<Wrench>(buf, 40)) == Status::kOk);
    for (std::size_t j = 0; j < wrenches_per_contact(fp); ++j) w.push_back(buf[j]);
  }
  if (kind == 3) {  // duplicates
    const std::size_t n = w.size();
    for (std::size_t i = 0; i < n; i += 2) w.push_back(w[i]);
  }
  return w;
}

}  // namespace

TEST_CASE("hull: closed forms (hypercube, cross-polytope, simplex off the origin)") {
  auto h = std::make_unique<Hull>();
  std::vector<Wrench> cube;
  for (int m = 0; m < 64; ++m) {
    Wrench w;
    for (int k = 0; k < 6; ++k) w(k) = (m >> k) & 1 ? 1 : -1;
    cube.push_back(w);
  }
  HullResult r = hull_of(*h, cube);
  CHECK(r.rank == 6);
  CHECK(r.force_closure);
  CHECK(r.epsilon == doctest::Approx(1).epsilon(1e-12));
  CHECK(r.volume == doctest::Approx(64).epsilon(sgtest::tol(1e-12)));
  CHECK(r.vertices == 64);
  HullResult fe;
  REQUIRE(h->epsilon(Span<const Wrench>(cube.data(), cube.size()), HullParams{}, &fe) == Status::kOk);
  CHECK(fe.epsilon == doctest::Approx(1).epsilon(sgtest::tol(1e-12)));
  CHECK_FALSE(fe.volume_valid);

  std::vector<Wrench> cross;
  for (int k = 0; k < 6; ++k) {
    cross.push_back(Wrench::Unit(k));
    cross.push_back(-Wrench::Unit(k));
  }
  r = hull_of(*h, cross);
  CHECK(r.force_closure);
  CHECK(r.epsilon == doctest::Approx(1 / std::sqrt(6.0)).epsilon(sgtest::tol(1e-12)));
  CHECK(r.volume == doctest::Approx(64.0 / 720).epsilon(sgtest::tol(1e-12)));
  CHECK(r.facets == 64);

  std::vector<Wrench> simplex;
  for (int k = 0; k < 6; ++k) simplex.push_back(Wrench::Unit(k) + Wrench::Constant(0.1));
  simplex.push_back(Wrench::Constant(0.1));
  r = hull_of(*h, simplex);
  CHECK(r.rank == 6);
  CHECK_FALSE(r.force_closure);
  CHECK(r.epsilon == 0);
  CHECK(r.volume == doctest::Approx(1.0 / 720).epsilon(sgtest::tol(1e-12)));
}

TEST_CASE("hull: degenerate input has a defined answer") {
  auto h = std::make_unique<Hull>();
  CHECK(hull_of(*h, {}).rank == 0);
  CHECK(hull_of(*h, {Wrench::Zero(), Wrench::Zero()}).rank == 0);
  std::vector<Wrench> plane5;  // a 5-D set: last coordinate 0
  sgtest::Rng rng(sgtest::g_seed);
  for (int i = 0; i < 40; ++i) {
    Wrench w;
    for (int k = 0; k < 5; ++k) w(k) = rng.uniform(-1, 1);
    w(5) = 0;
    plane5.push_back(w);
  }
  HullResult r = hull_of(*h, plane5);
  CHECK(r.rank == 5);
  CHECK_FALSE(r.force_closure);
  CHECK(r.volume == 0);
  // Two point contacts with friction: epsilon is exactly 0.
  FrictionParams fp;
  std::vector<Wrench> two;
  Wrench buf[8];
  REQUIRE(contact_wrenches(Vec3(0.04, 0, 0), Vec3(1, 0, 0), Vec3::Zero(), 0.04, fp, Span<Wrench>(buf, 8)) == Status::kOk);
  two.insert(two.end(), buf, buf + 8);
  REQUIRE(contact_wrenches(Vec3(-0.04, 0, 0), Vec3(-1, 0, 0), Vec3::Zero(), 0.04, fp, Span<Wrench>(buf, 8)) == Status::kOk);
  two.insert(two.end(), buf, buf + 8);
  r = hull_of(*h, two);
  CHECK_FALSE(r.force_closure);
  CHECK(r.epsilon == 0);
  // Soft fingers resist the torque about the contact line: force closure.
  fp.model = ContactModel::kSoftFinger;
  two.clear();
  Wrench sb[10];
  REQUIRE(contact_wrenches(Vec3(0.04, 0, 0), Vec3(1, 0, 0), Vec3::Zero(), 0.04, fp, Span<Wrench>(sb, 10)) == Status::kOk);
  two.insert(two.end(), sb, sb + 10);
  REQUIRE(contact_wrenches(Vec3(-0.04, 0, 0), Vec3(-1, 0, 0), Vec3::Zero(), 0.04, fp, Span<Wrench>(sb, 10)) == Status::kOk);
  two.insert(two.end(), sb, sb + 10);
  r = hull_of(*h, two);
  CHECK(r.force_closure);
  CHECK(r.epsilon > 0);
}

TEST_CASE("hull: errors are statuses") {
  auto h = std::make_unique<Hull>();
  std::vector<Wrench> w(10, Wrench::Ones());
  w[3](2) = std::numeric_limits<Real>::quiet_NaN();
  HullResult r;
  CHECK(h->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r) == Status::kInvalidArgument);
  std::vector<Wrench> many(201, Wrench::Ones());
  CHECK(h->compute(Span<const Wrench>(many.data(), many.size()), HullParams{}, &r) == Status::kCapacityExceeded);
  // A pool too small for the hull of 64 cone edges runs out: a status, never an overflow.
  auto tiny = std::make_unique<Hull6<200, 50>>();
  sgtest::Rng rng(sgtest::g_seed + 5);
  const std::vector<Wrench> g = random_grasp(rng, 8, FrictionParams{}, 0);
  CHECK(tiny->compute(Span<const Wrench>(g.data(), g.size()), HullParams{}, &r) == Status::kCapacityExceeded);
  CHECK(tiny->facet_slots_used() <= tiny->facet_capacity());
  HullParams bad;
  bad.distance_tolerance = 0;
  CHECK(h->compute(Span<const Wrench>(g.data(), g.size()), bad, &r) == Status::kInvalidArgument);
}

namespace {

// A hull whose lists are separate buffers, each followed by a guard zone, so
// a write past a list's end is seen in any build (in Hull6 the lists share one
// object, where AddressSanitizer cannot see it). The buffers are a base
// initialised before HullBase, which takes their addresses.
struct GuardedBuffers {
  static constexpr std::size_t kGuard = 256;
  static constexpr std::uint32_t kMark = 0xDEADBEEFu;
  std::size_t max_facets, max_points;
  std::vector<HullFacet> facets;
  std::vector<std::uint32_t> a, b, c;
  std::vector<std::int32_t> next;
  std::vector<Wrench> jog;
  std::vector<Real> work;
  GuardedBuffers(std::size_t mf, std::size_t mp)
      : max_facets(mf), max_points(mp), facets(mf), a(mf + kGuard, kMark), b(mf + kGuard, kMark),
        c(mf + kGuard, kMark), next(mp + kGuard, static_cast<std::int32_t>(kMark)), jog(mp), work(6 * mp) {}
  std::size_t guard_writes() const {
    std::size_t bad = 0;
    for (const auto* v : {&a, &b, &c})
      for (std::size_t i = max_facets; i < v->size(); ++i) bad += (*v)[i] != kMark;
    for (std::size_t i = max_points; i < next.size(); ++i) bad += next[i] != static_cast<std::int32_t>(kMark);
    return bad;
  }
};

struct GuardedHull : GuardedBuffers, HullBase {
  GuardedHull(std::size_t mf, std::size_t mp)
      : GuardedBuffers(mf, mp),
        HullBase(facets.data(), mf, a.data(), b.data(), c.data(), next.data(), jog.data(), work.data(), mp) {}
};

}  // namespace

TEST_CASE("hull: a facet pool too small is a status, never a write past a list's end") {
  // A facet that died while on the pending stack had its slot reused and
  // its id pushed again: the stack, sized for the pool, grew past its end
  // (random 6-D clouds of 20-140 points with pools of 28-51 facets).
  sgtest::Rng rng(sgtest::g_seed + 11);
  auto big = std::make_unique<Hull>();
  const std::size_t max_points = 200;
  std::size_t runs = 0, full = 0;
  for (int trial = 0; trial < 120; ++trial) {
    std::vector<Wrench> w(static_cast<std::size_t>(20 + trial));
    for (Wrench& x : w)
      for (int k = 0; k < 6; ++k) x(k) = rng.uniform(-1, 1) + rng.uniform(-1, 1) + rng.uniform(-1, 1);
    HullResult want;
    REQUIRE(big->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &want) == Status::kOk);
    for (std::size_t mf = 7; mf <= 64; ++mf) {
      auto h = std::make_unique<GuardedHull>(mf, max_points);
      HullResult r;
      const Status s = h->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r);
      ++runs;
      INFO("trial " << trial << ", " << w.size() << " points, " << mf << " facets");
      REQUIRE(h->guard_writes() == 0);
      CHECK((s == Status::kOk || s == Status::kCapacityExceeded));
      if (s == Status::kOk) {
        ++full;
        CHECK(r.facets == want.facets);
        CHECK(r.force_closure == want.force_closure);
      }
    }
  }
  MESSAGE(runs << " hulls with small pools (" << full << " fitted), no write past any list");
}

namespace {
// Case i of the random-grasp comparison below (the generator's state carries
// over from case to case): friction, contacts and kind cycle with i.
std::vector<Wrench> random_case(sgtest::Rng& rng, int i, int* contacts, int* kind) {
  const Real mus[] = {0.2, 0.5, 1.0};
  const std::uint32_t edges[] = {4, 6, 8};
  FrictionParams fp;
  fp.mu = mus[i % 3];
  fp.cone_edges = edges[(i / 3) % 3];
  fp.model = (i % 7 == 0) ? ContactModel::kSoftFinger : ContactModel::kPointWithFriction;
  *contacts = 3 + (i / 9) % 6;  // 3..8
  *kind = (i % 11 == 0) ? 1 : (i % 5 == 0 ? 2 : (i % 13 == 0 ? 3 : 0));
  return random_grasp(rng, *contacts, fp, *kind);
}
}  // namespace

// A simplicial complex whose facets are the joins of A's and B's faces
// (each a vertex triple, B's indices offset by `offset`), in the shuffled
// vertex orders of `rng`, with every facet's neighbours found by brute force
// (the facet holding all its vertices but one). The join of two closed
// surfaces is a closed 5-D pseudo-manifold, orientable when both are.
std::vector<HullFacet> join_of(const std::vector<std::array<int, 3>>& a,
                               const std::vector<std::array<int, 3>>& b, int offset, sgtest::Rng& rng) {
  std::vector<HullFacet> f;
  for (const auto& x : a) {
    for (const auto& y : b) {
      HullFacet h{};
      std::array<int, 6> v = {x[0], x[1], x[2], y[0] + offset, y[1] + offset, y[2] + offset};
      std::shuffle(v.begin(), v.end(), rng.gen);
      for (int k = 0; k < 6; ++k) h.vertex[k] = static_cast<std::uint16_t>(v[static_cast<std::size_t>(k)]);
      h.alive = true;
      f.push_back(h);
    }
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    for (int k = 0; k < 6; ++k) {
      int found = 0;
      for (std::size_t j = 0; j < f.size(); ++j) {
        if (j == i) continue;
        int shared = 0;
        for (int m = 0; m < 6; ++m) {
          if (m == k) continue;
          for (int q = 0; q < 6; ++q) shared += f[j].vertex[q] == f[i].vertex[m] ? 1 : 0;
        }
        if (shared == 5) {
          f[i].neighbor[k] = static_cast<std::uint32_t>(j);
          ++found;
        }
      }
      REQUIRE(found == 1);  // a pseudo-manifold: each ridge on exactly two facets
    }
  }
  return f;
}

double unsigned_volume(const std::vector<HullFacet>& f, const std::vector<Wrench>& p) {
  double v = 0;
  for (const HullFacet& h : f) {
    Eigen::Matrix<double, 6, 6> m;
    for (int k = 0; k < 6; ++k) m.col(k) = p[h.vertex[k]].cast<double>();
    v += std::abs(m.determinant()) / 720;
  }
  return v;
}

TEST_CASE("hull: the signed volume walk on a free sum of tetrahedra, a non-orientable join and two pieces") {
  sgtest::Rng rng(sgtest::g_seed + 61);
  // Tetrahedra P and Q about the origin; P in the first three coordinates,
  // Q in the last three. Their free sum conv(P x 0, 0 x Q) is a 6-polytope
  // whose boundary is the join of their boundaries and whose volume is
  // vol(P) vol(Q) 3! 3! / 6!.
  const std::vector<std::array<int, 3>> tet = {{{0, 1, 2}}, {{0, 1, 3}}, {{0, 2, 3}}, {{1, 2, 3}}};
  Eigen::Matrix<double, 3, 4> P, Q;
  P << 1, -0.4, -0.3, -0.2, 0.1, 0.9, -0.5, -0.4, -0.2, 0.1, 0.8, -0.7;
  Q << 0.5, -0.2, -0.1, -0.2, 0.1, 0.6, -0.4, -0.3, 0.2, -0.1, 0.7, -0.6;
  const auto tet_volume = [](const Eigen::Matrix<double, 3, 4>& t) {
    Eigen::Matrix3d e;
    for (int k = 0; k < 3; ++k) e.col(k) = t.col(k + 1) - t.col(0);
    return std::abs(e.determinant()) / 6;
  };
  std::vector<Wrench> pts(8, Wrench::Zero());
  for (int k = 0; k < 4; ++k) {
    pts[static_cast<std::size_t>(k)].head<3>() = P.col(k).cast<Real>();
    pts[static_cast<std::size_t>(k + 4)].tail<3>() = Q.col(k).cast<Real>();
  }
  const double closed_form = tet_volume(P) * tet_volume(Q) * 36 / 720;
  std::vector<std::uint32_t> sign(64), queue(64);
  // The walk over all of f (every facet live), about the origin.
  const auto walk = [&](const std::vector<HullFacet>& f, const std::vector<Wrench>& p, Real* v) {
    return detail::signed_volume(f.data(), f.size(), static_cast<std::uint32_t>(f.size()), p.data(),
                                 Wrench::Zero(), sign.data(), queue.data(), v);
  };
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<HullFacet> f = join_of(tet, tet, 4, rng);
    REQUIRE(f.size() == 16);
    Real v = 0;
    CHECK(walk(f, pts, &v));
    CHECK(static_cast<double>(v) == doctest::Approx(closed_form).epsilon(sgtest::tol(1e-12)));
  }
  // The same points through compute(): the free sum's hull.
  {
    auto h = std::make_unique<Hull>();
    const HullResult r = hull_of(*h, pts);
    CHECK(r.facets == 16);
    CHECK(static_cast<double>(r.volume) == doctest::Approx(closed_form).epsilon(sgtest::tol(1e-12)));
  }

  // The join of the projective plane (6 vertices, 10 triangles) with a
  // tetrahedron's boundary: closed and connected, but not orientable, so the
  // signs the walk carries disagree on some ridge it did not cross.
  const std::vector<std::array<int, 3>> rp2 = {{{0, 1, 2}}, {{0, 2, 3}}, {{0, 3, 4}}, {{0, 4, 5}},
                                               {{0, 5, 1}}, {{1, 2, 4}}, {{2, 3, 5}}, {{3, 4, 1}},
                                               {{4, 5, 2}}, {{5, 1, 3}}};
  std::vector<Wrench> q(10);
  for (Wrench& x : q) x = Wrench::NullaryExpr([&] { return static_cast<Real>(rng.uniform(-1, 1)); });
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<HullFacet> f = join_of(rp2, tet, 6, rng);
    REQUIRE(f.size() == 40);
    Real v = 0;
    CHECK_FALSE(walk(f, q, &v));
    CHECK(static_cast<double>(v) == doctest::Approx(unsigned_volume(f, q)).epsilon(sgtest::tol(1e-12)));
  }

  // Two free sums side by side (the second's indices shifted by 8): the walk
  // reaches half the live facets and falls back.
  {
    std::vector<HullFacet> f = join_of(tet, tet, 4, rng);
    std::vector<HullFacet> g = join_of(tet, tet, 4, rng);
    for (HullFacet& h : g) {
      for (int k = 0; k < 6; ++k) {
        h.vertex[k] = static_cast<std::uint16_t>(h.vertex[k] + 8);
        h.neighbor[k] += 16;
      }
      f.push_back(h);
    }
    std::vector<Wrench> two = pts;
    for (const Wrench& x : pts) two.push_back(x + Wrench::Constant(3));
    Real v = 0;
    CHECK_FALSE(walk(f, two, &v));
    CHECK(static_cast<double>(v) == doctest::Approx(unsigned_volume(f, two)).epsilon(sgtest::tol(1e-12)));
  }
}

TEST_CASE("hull: a flat patch's hull whose facets fold over has qhull's volume") {
  // Case 8855 of the comparison below at SLICEGRASP_SEED=1: one flat patch,
  // 8 contacts, 80 wrenches. Near-coplanar points left 13 of its 2,553
  // facets folded over their neighbours (every point still inside every
  // facet); the volume summed |det| over the facets and came out 0.8 % above
  // qhull's (0.0067567 against 0.0067043, which "Qt" and "QJ" agree on).
  sgtest::Rng rng(1 + 6);
  std::vector<Wrench> w;
  int contacts = 0, kind = 0;
  for (int i = 0; i <= 8855; ++i) w = random_case(rng, i, &contacts, &kind);
  REQUIRE(contacts == 8);
  REQUIRE(kind == 1);
  auto h = std::make_unique<Hull>();
  HullResult r;
  const Status st = h->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r);
  if (HullNumerics::kFloat && st == Status::kDegenerate) {
    // In float this patch is below the distance tolerance (the comparison
    // below allows kDegenerate for such a flat patch): nothing to compare.
    MESSAGE("float: kDegenerate, as allowed for a flat patch below float's resolution");
    return;
  }
  REQUIRE(st == Status::kOk);
  const sgtest::QhullAnswer q = sgtest::qhull_wrench_hull(w);
  REQUIRE(q.ok);
  REQUIRE(r.rank == 6);
  // The folds are there: the facets' simplices, unsigned, add up to more.
  Wrench c = Wrench::Zero();
  for (const Wrench& x : w) c += x;
  c /= static_cast<Real>(w.size());
  double unsigned_sum = 0;
  for (std::size_t i = 0; i < h->facet_slots_used(); ++i) {
    const HullFacet& f = h->facet(i);
    if (!f.alive) continue;
    Eigen::Matrix<double, 6, 6> m;
    for (int k = 0; k < 6; ++k) m.col(k) = (w[f.vertex[k]] - c).cast<double>();
    unsigned_sum += std::abs(m.determinant()) / 720;
  }
  MESSAGE("volume " << r.volume << ", qhull " << q.volume << ", unsigned facet sum " << unsigned_sum);
  if (!HullNumerics::kFloat) CHECK(unsigned_sum > q.volume * 1.001);
  CHECK(static_cast<double>(r.volume) == doctest::Approx(q.volume).epsilon(sgtest::tol_float(1e-9, 5e-2)));
}

TEST_CASE("hull: force closure, epsilon and volume agree with qhull on random grasps; epsilon() agrees with the hull") {
  const char* env = std::getenv("SLICEGRASP_HULL_CASES");
  const int cases = env != nullptr ? std::atoi(env) : 10000;
  auto h = std::make_unique<Hull>();
  sgtest::Rng rng(sgtest::g_seed + 6);
  int fc = 0, compared = 0, qhull_failed = 0, flat_unresolved = 0, qhull_unresolved = 0;
  double worst_eps = 0, worst_vol = 0, worst_fast = 0;
  // Real = float: epsilon to 2e-3 and volume to 5e-2 relative (the worst of
  // 10,000 cases measured 6.3e-4 and 6.9e-3, on thin hulls; the volume 1.9e-2
  // before its simplices were signed across the ridges); double: 1e-9.
  const double eps_tol = sgtest::tol_float(1e-9, 2e-3), vol_tol = sgtest::tol_float(1e-9, 5e-2);
  for (int i = 0; i < cases; ++i) {
    int contacts = 0, kind = 0;
    const std::vector<Wrench> w = random_case(rng, i, &contacts, &kind);
    CAPTURE(i);
    CAPTURE(contacts);
    CAPTURE(kind);
    // One flat patch (kind 1) is never force closure, and its hull is thin:
    // with Real = float its thinnest extent can lie below the distance
    // tolerance (2e-6 of the largest coordinate), where the hull may be called
    // lower-dimensional, full, or (after the joggles) kDegenerate. Then only
    // "not force closure" is checked.
    const bool float_flat = HullNumerics::kFloat && kind == 1;
    HullResult r;
    const Status st = h->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r);
    if (float_flat && st == Status::kDegenerate) {
      ++flat_unresolved;
      continue;
    }
    REQUIRE(st == Status::kOk);
    const double surface = hull_surface(*h, w);  // of compute()'s hull: epsilon() below replaces it
    HullResult fast;
    REQUIRE(h->epsilon(Span<const Wrench>(w.data(), w.size()), HullParams{}, &fast) == Status::kOk);
    CHECK(fast.rank == r.rank);
    CHECK(fast.force_closure == r.force_closure);
    if (r.force_closure) {
      const double e = std::abs(fast.epsilon - r.epsilon) / r.epsilon;
      worst_fast = std::max(worst_fast, e);
      CHECK(e < eps_tol);
    }
    // qhull's "Qt" stops on some thin hulls of flat patches (a precision
    // error) where "Qt C-0" builds them: ours must agree with that.
    const sgtest::QhullAnswer q = sgtest::qhull_wrench_hull(w, true);
    if (float_flat && (!q.ok || r.rank < 6)) {
      ++flat_unresolved;
      CHECK_FALSE(r.force_closure);
      continue;
    }
    if (!q.ok && q.error != qh_ERRsingular) {  // qhull stopped on another error: no reference
      ++qhull_unresolved;
      continue;
    }
    if (!q.ok) {  // qhull found the input singular: ours must call it lower-dimensional
      ++qhull_failed;
      CHECK(r.rank < 6);
      continue;
    }
    ++compared;
    REQUIRE(r.rank == 6);
    const bool q_fc = q.min_distance > HullParams{}.closure_tolerance;
    CHECK(r.force_closure == q_fc);
    fc += r.force_closure;
    if (r.force_closure && q_fc) {
      const double e = std::abs(r.epsilon - q.min_distance) / q.min_distance;
      worst_eps = std::max(worst_eps, e);
      CHECK(e < eps_tol);
    }
    // A hull recovered on a joggled copy is exact to about its move: points
    // moved by up to sqrt(6) joggle change the volume by at most that times
    // the surface (to first order; twice that allowed).
    const double v = std::abs(r.volume - q.volume) / q.volume;
    const double v_joggle = 2 * std::sqrt(6.0) * static_cast<double>(r.joggle) * surface / q.volume;
    worst_vol = std::max(worst_vol, v);
    CHECK(v < vol_tol + v_joggle);
  }
  MESSAGE(cases << " cases: " << compared << " compared with qhull, " << qhull_failed
                << " lower-dimensional, " << qhull_unresolved << " that qhull could not build, " << flat_unresolved << " flat patches below float's resolution, "
                << fc << " force closure; worst relative error epsilon " << worst_eps << ", volume "
                << worst_vol << "; epsilon() vs hull " << worst_fast);
  CHECK(fc > compared / 10);
}

TEST_CASE("hull: epsilon() stopped early brackets the exact epsilon and keeps its decisions") {
  // stop_below: epsilon() may stop once it has proved epsilon < stop_below and
  // decided force closure and epsilon >= decide_at. Against the exact answer:
  // lower <= epsilon <= upper, and both decisions equal.
  auto h = std::make_unique<Hull>();
  sgtest::Rng rng(sgtest::g_seed + 17);
  int early = 0, cases = 0;
  for (int i = 0; i < 600; ++i) {
    FrictionParams fp;
    fp.mu = (i % 2 == 0) ? Real(0.5) : Real(1.0);
    const int contacts = 3 + i % 6;
    const std::vector<Wrench> w = random_grasp(rng, contacts, fp, 0);
    const Span<const Wrench> ws(w.data(), w.size());
    HullResult exact;
    REQUIRE(h->epsilon(ws, HullParams{}, &exact) == Status::kOk);
    if (exact.rank < 6) continue;
    ++cases;
    HullParams p;
    p.decide_at = Real(0.01) * static_cast<Real>(i % 5);  // 0 .. 0.04
    // Around the true value: sometimes above it (may stop), sometimes below (must not).
    p.stop_below = exact.epsilon * rng.uniform(0.5, 2.0) + rng.uniform(0, 0.02);
    HullResult r;
    REQUIRE(h->epsilon(ws, p, &r) == Status::kOk);
    CAPTURE(i);
    CHECK(r.force_closure == exact.force_closure);
    CHECK((r.epsilon >= p.decide_at) == (exact.epsilon >= p.decide_at));
    if (r.epsilon_exact) {
      CHECK(r.epsilon == doctest::Approx(exact.epsilon).epsilon(1e-9));
    } else {
      ++early;
      CHECK(r.epsilon_upper < p.stop_below);
      CHECK(r.epsilon <= exact.epsilon * (1 + 1e-9) + 1e-12);
      CHECK(r.epsilon_upper >= exact.epsilon * (1 - 1e-9) - 1e-12);
    }
  }
  MESSAGE(early << " of " << cases << " stopped early");
  CHECK(early > cases / 10);
  CHECK(early < cases);
  HullParams nan;
  nan.stop_below = std::numeric_limits<Real>::quiet_NaN();
  HullResult r;
  const std::vector<Wrench> w = random_grasp(rng, 4, FrictionParams{}, 0);
  CHECK(h->epsilon(Span<const Wrench>(w.data(), w.size()), nan, &r) == Status::kInvalidArgument);
}

TEST_CASE("hull: upper-bound hints never change an answer, and a good hint stops the hull at once") {
  // Hints only bound epsilon from above. Without stop_below the answer must be
  // the exact one whatever the hints; with stop_below, the early answer must
  // still bracket the exact epsilon and keep both decisions. The exact weakest
  // direction as a hint proves the upper bound before the first iteration, so
  // a stop_below just above epsilon ends the hull in fewer facets than
  // without it; its upper bound is then epsilon itself.
  auto h = std::make_unique<Hull>();
  sgtest::Rng rng(sgtest::g_seed + 29);
  int cases = 0, fewer = 0;
  for (int i = 0; i < 300; ++i) {
    const int contacts = 3 + i % 6;
    const std::vector<Wrench> w = random_grasp(rng, contacts, FrictionParams{}, 0);
    const Span<const Wrench> ws(w.data(), w.size());
    HullResult exact;
    REQUIRE(h->epsilon(ws, HullParams{}, &exact) == Status::kOk);
    if (!exact.force_closure) continue;
    ++cases;
    CHECK(exact.upper_direction.isApprox(exact.weakest));
    Wrench hints[4];
    hints[0] = Wrench::Zero();                                       // ignored
    hints[1] = Wrench::Constant(std::numeric_limits<Real>::quiet_NaN());  // ignored
    for (int k = 0; k < 6; ++k) hints[2](k) = rng.uniform(-1, 1);    // any direction
    hints[3] = Real(3) * exact.weakest;                              // the best one, any length
    HullParams p;
    p.upper_hints = hints;
    p.num_upper_hints = 4;
    HullResult r;
    REQUIRE(h->epsilon(ws, p, &r) == Status::kOk);
    CAPTURE(i);
    CHECK(r.epsilon_exact);
    CHECK(r.epsilon == doctest::Approx(exact.epsilon).epsilon(1e-9));
    CHECK(r.force_closure == exact.force_closure);

    p.decide_at = Real(0.01);
    p.stop_below = exact.epsilon * Real(1.001) + Real(1e-9);
    HullParams plain = p;
    plain.num_upper_hints = 0;
    HullResult a, b;
    REQUIRE(h->epsilon(ws, p, &a) == Status::kOk);
    REQUIRE(h->epsilon(ws, plain, &b) == Status::kOk);
    CHECK(a.force_closure == exact.force_closure);
    CHECK((a.epsilon >= p.decide_at) == (exact.epsilon >= p.decide_at));
    CHECK(a.epsilon <= exact.epsilon * (1 + 1e-9) + 1e-12);
    CHECK(a.epsilon_upper >= exact.epsilon * (1 - sgtest::tol(1e-9)) - sgtest::tol(1e-12));
    if (!a.epsilon_exact) {
      CHECK(a.epsilon_upper == doctest::Approx(exact.epsilon).epsilon(sgtest::tol(1e-9)));
      // The direction that proved the bound has that support value.
      Real hmax = -1;
      for (const Wrench& x : w) hmax = std::max(hmax, a.upper_direction.dot(x));
      CHECK(hmax == doctest::Approx(a.epsilon_upper).epsilon(1e-9));
    }
    if (a.facets < b.facets) ++fewer;
  }
  MESSAGE(fewer << " of " << cases << " force-closure sets needed fewer facets with the hint");
  CHECK(cases > 100);
  CHECK(fewer > cases / 2);
}
