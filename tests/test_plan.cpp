// test_plan.cpp — plan() end to end, against a candidate-by-candidate recomputation
// and against qhull.
#include <doctest/doctest.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <string>

#include "slicegrasp/plan.hpp"
#include "support/precision.hpp"
#include "support/qhull_ref.hpp"
#include "support/same_plan.hpp"
#include "support/seed.hpp"
#include "support/shapes.hpp"

using namespace slicegrasp;

namespace {
using Storage = PlannerStorage<12000, 6000, 1024, 40000>;
using CachedStorage = PlannerStorage<12000, 6000, 1024, 40000, 1024>;  // two passes
}

TEST_CASE("plan: counts, ranking and every best grasp checked independently") {
  sgtest::Rng rng(sgtest::g_seed + 3);
  const sgtest::Cloud objects[] = {
      sgtest::cylinder_surface(rng, 6000, Real(0.03), Real(0.18)),
      sgtest::box_surface(rng, 6000, Vec3(0.07, 0.035, 0.004)),
      sgtest::box_surface(rng, 3000, Vec3::Constant(0.01)),
      sgtest::fibonacci_sphere(4000, Real(0.04)),
  };
  auto st = std::make_unique<Storage>();
  auto cached = std::make_unique<CachedStorage>();
  auto res = std::make_unique<PlanResult>();
  const GripperModel g = default_gripper();
  std::size_t shortcuts = 0, two_pass_shortcuts = 0;
  // The default threshold, and one that leaves some objects with fewer found
  // grasps than K, so force-closure grasps that are not found get ranked too.
  for (const Real threshold : {Real(0.01), Real(0.1)})
  for (const sgtest::Cloud& c : objects) {
    CAPTURE(threshold);
    PlanParams p;
    p.best_k = 8;
    p.quality.epsilon_threshold = threshold;
    REQUIRE(plan(c.view(true), g, p, *st, res.get()) == Status::kOk);
    const std::string cls = to_string(res->object.cls);
    CAPTURE(cls);
    CHECK(res->tested == res->pool_size);
    CHECK(res->evaluated + res->hull_capacity_errors + res->hull_failures == res->contacts.both_fingers);
    CHECK(res->hull_failures == 0);
    CHECK(res->found <= res->force_closure);
    CHECK(res->force_closure <= res->evaluated);
    CHECK(res->hull_capacity_errors == 0);
    CHECK(res->num_best == std::min<std::size_t>(8, res->evaluated));
    if (threshold == Real(0.01)) CHECK(res->found > 0);

    // Recompute every candidate one by one and rank them ourselves.
    auto hull = std::make_unique<Hull6<kMaxWrenchesPerGrasp, 40000>>();
    std::vector<Wrench> scratch(kMaxWrenchesPerGrasp);
    struct Row { bool found; bool fc; Real q; std::size_t index; };
    std::vector<Row> rows;
    std::size_t found = 0, fc = 0;
    for (std::size_t i = 0; i < res->pool_size; ++i) {
      GraspContacts gc;
      REQUIRE(find_contacts(st->octree, g, st->pool[i], p.slice, &gc) == Status::kOk);
      if (gc.outcome != Outcome::kBothFingers) continue;
      GraspQuality q;
      REQUIRE(evaluate_grasp(gc, res->cog, res->rho, p.quality, *hull, Span<Wrench>(scratch.data(), scratch.size()), &q) == Status::kOk);
      rows.push_back({q.found, q.force_closure, q.q, i});
      found += q.found;
      fc += q.force_closure;
    }
    // plan() stops the hull of grasps that cannot enter the best K (the
    // ranking shortcut); the exact evaluation here must agree on every count.
    CHECK(found == res->found);
    CHECK(fc == res->force_closure);
    MESSAGE(res->quality_shortcuts << " of " << res->evaluated << " grasps took the ranking shortcut");
    shortcuts += res->quality_shortcuts;
    PlanParams exact = p;  // the same plan without the shortcut: the same answer
    exact.exact_quality = true;
    auto res2 = std::make_unique<PlanResult>();
    REQUIRE(plan(c.view(true), g, exact, *st, res2.get()) == Status::kOk);
    CHECK(res2->quality_shortcuts == 0);
    sgtest::check_same_plan(*res2, *res);
    // Two passes over a grasp cache: the same answer again.
    auto res3 = std::make_unique<PlanResult>();
    REQUIRE(plan(c.view(true), g, p, *cached, res3.get()) == Status::kOk);
    CHECK(res3->two_pass);
    CHECK_FALSE(res->two_pass);
    two_pass_shortcuts += res3->quality_shortcuts;
    sgtest::check_same_plan(*res3, *res);
    for (std::size_t i = 0; i < res3->pool_size; ++i) {  // the pool is back in pool order
      CHECK(cached->pool[i].index == i);
    }
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
      if (a.found != b.found) return a.found;
      if (a.fc != b.fc) return a.fc;
      return a.q > b.q;
    });
    for (std::size_t k = 0; k < res->num_best; ++k) {
      CAPTURE(k);
      CHECK(res->best[k].candidate.index == rows[k].index);
      CHECK(res->best[k].quality.q == rows[k].q);
      CHECK(res->best[k].quality.epsilon_exact);
      // The fast epsilon against qhull on the same wrenches.
      const RankedGrasp& b = res->best[k];
      std::vector<Wrench> w;
      Wrench buf[40];
      for (std::size_t j = 0; j < b.contacts.num_contacts; ++j) {
        REQUIRE(contact_wrenches(b.contacts.contacts[j].position, b.contacts.contacts[j].normal, res->cog, res->rho, p.quality.friction, Span<Wrench>(buf, 40)) == Status::kOk);
        w.insert(w.end(), buf, buf + 8);
      }
      const sgtest::QhullAnswer ref = sgtest::qhull_wrench_hull(w);
      if (ref.ok && ref.force_closure) CHECK(b.quality.epsilon == doctest::Approx(ref.min_distance).epsilon(sgtest::tol(1e-9)));
      if (k > 0 && res->best[k].quality.found == res->best[k - 1].quality.found &&
          res->best[k].quality.force_closure == res->best[k - 1].quality.force_closure) {
        CHECK(res->best[k].quality.q <= res->best[k - 1].quality.q);
      }
    }
  }
  CHECK(shortcuts > 0);  // the shortcut was exercised, not just allowed
  CHECK(two_pass_shortcuts > shortcuts);  // pass 1 stops every hull it can
}

TEST_CASE("plan: objects narrower than palm_grasp_min_width() are pinched by the twins") {
  // With the palm on it, nothing narrower than palm_grasp_min_width() (57.6 mm for
  // the default gripper, closed form) is reached by the closing fingers, so every
  // advancing candidate misses; the pinch twins grasp it. Before the twins these
  // objects found 0 grasps.
  sgtest::Rng rng(sgtest::g_seed + 11);
  struct Case { const char* name; sgtest::Cloud cloud; };
  const Case cases[] = {
      {"sphere 20 mm (3-D small)", sgtest::fibonacci_sphere(3000, Real(0.010))},
      {"sphere 44 mm (3-D large)", sgtest::fibonacci_sphere(4000, Real(0.022))},
      {"sphere 56 mm (3-D large)", sgtest::fibonacci_sphere(4000, Real(0.028))},
      {"cylinder 24 mm x 180 mm (1-D)", sgtest::cylinder_surface(rng, 8000, Real(0.012), Real(0.18))},
      {"cylinder 50 mm x 180 mm (1-D)", sgtest::cylinder_surface(rng, 8000, Real(0.025), Real(0.18))},
      {"plate 60 x 60 x 5 mm (2-D)", sgtest::box_surface(rng, 8000, Vec3(0.03, 0.03, 0.0025))},
  };
  auto st = std::make_unique<Storage>();
  auto res = std::make_unique<PlanResult>();
  const GripperModel g = default_gripper();
  REQUIRE(palm_grasp_min_width(g) > Real(0.056));
  for (const Case& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    PlanParams p;
    REQUIRE(plan(c.cloud.view(true), g, p, *st, res.get()) == Status::kOk);
    CHECK(res->found > 0);
    std::size_t advancing = 0, twins = 0, twins_both = 0;
    for (std::size_t i = 0; i < res->pool_size; ++i) {
      const GraspCandidate& cand = st->pool[i];
      GraspContacts gc;
      REQUIRE(find_contacts(st->octree, g, cand, p.slice, &gc) == Status::kOk);
      const bool both = gc.outcome == Outcome::kBothFingers;
      if (cand.max_advance > 0) {
        ++advancing;
        // the closed form: the fingers meet first (the plate: they meet above its far edge)
        CHECK_FALSE(both);
      } else if (cand.pinch_twin) {
        REQUIRE(i > 0);
        CHECK((cand.start.R - st->pool[i - 1].start.R).norm() == 0);
        CHECK(cand.fixed_standoff);
        CHECK(gc.outcome != Outcome::kStartCollision);
        ++twins;
        twins_both += both;
      }
    }
    CHECK(twins > 0);
    CHECK(twins_both > 0);
    if (res->object.cls != ObjectClass::k3DSmall) CHECK(advancing > 0);
    MESSAGE(name << ": pool " << res->pool_size << ", advancing " << advancing << ", twins " << twins
                   << " (" << twins_both << " reach both fingers), found " << res->found);
  }
}

TEST_CASE("plan: a small cube at random rotations is pinched across its faces") {
  // A cube's covariance is isotropic, so its PCA axes are set by sampling
  // noise; the samplers then met its faces obliquely and the 20 mm cube found
  // 0-4 grasps at most seeds (SLICEGRASP_SEED=7 and 10 found 0 in the test
  // above). Turned to the smallest box (pca.hpp), the frame is the faces'.
  sgtest::Rng rng(sgtest::g_seed + 17);
  auto st = std::make_unique<Storage>();
  auto res = std::make_unique<PlanResult>();
  const GripperModel g = default_gripper();
  std::size_t found = 0, found_pca = 0;
  for (int t = 0; t < 6; ++t) {
    CAPTURE(t);
    const Mat3 R = sgtest::random_rotation(rng);
    sgtest::Cloud c = sgtest::box_surface(rng, 3000, Vec3::Constant(Real(0.01)));
    c.transform(R, Vec3(0.3, 0.1, -0.2));
    PlanParams p;
    REQUIRE(plan(c.view(true), g, p, *st, res.get()) == Status::kOk);
    CHECK(res->object.box_aligned);
    CHECK(res->object.cls == ObjectClass::k3DSmall);
    CHECK(res->found > 0);
    found += res->found;
    for (int i = 0; i < 3; ++i) CHECK(res->object.extent()(i) == doctest::Approx(0.02).epsilon(0.01));
    p.classifier.box_align = false;
    REQUIRE(plan(c.view(true), g, p, *st, res.get()) == Status::kOk);
    CHECK_FALSE(res->object.box_aligned);
    found_pca += res->found;
  }
  MESSAGE("found over 6 rotations: " << found << " in the faces' frame, " << found_pca << " in the PCA frame");
  CHECK(found > 2 * found_pca);
}

TEST_CASE("plan: with a cog_override the pool is placed about it") {
  // Objects whose centre of gravity is set off their centre: every advancing
  // start must clear the points by the clearance plus the open fingers' height
  // as seen from the override (pool.hpp), and a twin is made only where the
  // points are narrower than palm_grasp_min_width() across the fingers.
  sgtest::Rng rng(sgtest::g_seed + 13);
  struct Case { const char* name; sgtest::Cloud cloud; Vec3 cog; };
  const Case cases[] = {
      {"sphere 44 mm, cog 15 mm off (3-D large)", sgtest::fibonacci_sphere(4000, Real(0.022)), Vec3(0.015, 0, 0)},
      {"cylinder 40 x 180 mm, cog 10 mm off the axis (1-D)",
       sgtest::cylinder_surface(rng, 8000, Real(0.02), Real(0.18)), Vec3(0, 0.01, 0)},
      {"plate 60 x 60 x 5 mm, cog 12 mm off (2-D)", sgtest::box_surface(rng, 8000, Vec3(0.03, 0.03, 0.0025)),
       Vec3(0.012, 0.005, 0)},
  };
  auto st = std::make_unique<Storage>();
  auto res = std::make_unique<PlanResult>();
  const GripperModel g = default_gripper();
  const FingerPoints open = finger_points(g, 0, g.finger.open_proximal, g.finger.open_distal);
  const Real open_height = std::max({g.finger.knuckle_height, open.distal_joint.y(), open.tip.y()});
  for (const Case& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    PlanParams p;
    p.use_cog_override = true;
    p.cog_override = c.cog;
    REQUIRE(plan(c.cloud.view(true), g, p, *st, res.get()) == Status::kOk);
    std::size_t twins = 0;
    for (std::size_t i = 0; i < res->pool_size; ++i) {
      const GraspCandidate& cand = st->pool[i];
      Real plus = 0, minus = 0, zmin = 1e9;
      for (std::size_t k = 0; k < c.cloud.size(); ++k) {
        const Real x = cand.start.to_gripper(c.cloud.point(k)).x();
        plus = std::max(plus, x);
        minus = std::max(minus, -x);
        zmin = std::min(zmin, cand.start.to_gripper(c.cloud.point(k)).z());
      }
      CAPTURE(i);
      if (cand.pinch_twin) {
        ++twins;
        CHECK(plus + minus < palm_grasp_min_width(g));
        CHECK(zmin > g.finger.knuckle_height);
      } else {
        CHECK(zmin >= open_height + p.pool.clearance - sgtest::tol(1e-9));
      }
    }
    CHECK(twins > 0);
    CHECK(res->found > 0);
  }
}

TEST_CASE("plan: no twin starts in collision when the open fingers lean inward") {
  // open_proximal +10 degrees: the open fingertips come within 19.4 mm of x = 0,
  // inside a 44 mm sphere's half-width, so the knuckle tops are not the front
  // there; a twin must clear the open fingers too.
  GripperModel g = default_gripper();
  g.finger.open_proximal = Real(10 * 3.14159265358979323846 / 180);
  REQUIRE(g.validate() == Status::kOk);
  const sgtest::Cloud c = sgtest::fibonacci_sphere(4000, Real(0.022));
  auto st = std::make_unique<Storage>();
  auto res = std::make_unique<PlanResult>();
  PlanParams p;
  REQUIRE(plan(c.view(true), g, p, *st, res.get()) == Status::kOk);
  std::size_t collisions = 0;
  for (std::size_t i = 0; i < res->pool_size; ++i) {
    if (!st->pool[i].pinch_twin) continue;
    GraspContacts gc;
    REQUIRE(find_contacts(st->octree, g, st->pool[i], p.slice, &gc) == Status::kOk);
    collisions += gc.outcome == Outcome::kStartCollision;
  }
  CHECK(collisions == 0);
}

TEST_CASE("plan: errors and limits") {
  const sgtest::Cloud s = sgtest::fibonacci_sphere(2000, Real(0.04));
  auto st = std::make_unique<Storage>();
  auto res = std::make_unique<PlanResult>();
  PlanParams p;
  p.best_k = 0;
  CHECK(plan(s.view(), default_gripper(), p, *st, res.get()) == Status::kInvalidArgument);
  p.best_k = kMaxBest + 1;
  CHECK(plan(s.view(), default_gripper(), p, *st, res.get()) == Status::kInvalidArgument);
  p.best_k = 3;
  CHECK(plan(PointSet{}, default_gripper(), p, *st, res.get()) == Status::kEmptyInput);
  auto small = std::make_unique<PlannerStorage<12000, 6000, 100, 40000>>();
  CHECK(plan(s.view(), default_gripper(), p, *small, res.get()) == Status::kCapacityExceeded);  // pool of 184
  CHECK(res->pool_size == 184);
  auto few_points = std::make_unique<PlannerStorage<1000, 1000, 1024, 1000>>();
  CHECK(plan(s.view(), default_gripper(), p, *few_points, res.get()) == Status::kCapacityExceeded);
  // a caller's own ranking bound would make one pass, two passes and exact mode disagree
  PlanParams ranked = p;
  ranked.quality.rank_above = Real(1.3);
  CHECK(plan(s.view(), default_gripper(), ranked, *st, res.get()) == Status::kInvalidArgument);
  // a centre of gravity so far away that rho overflows (was kOk with rho = inf)
  PlanParams far = p;
  far.use_cog_override = true;
  far.cog_override = Vec3(std::numeric_limits<Real>::max(), 0, 0);
  CHECK(plan(s.view(), default_gripper(), far, *st, res.get()) == Status::kInvalidArgument);
  // quality params are checked before any work: with no candidate on both
  // fingers evaluate_grasp() never ran, and a NaN mu gave kOk
  PlanParams nan_mu = p;
  nan_mu.quality.friction.mu = std::numeric_limits<Real>::quiet_NaN();
  CHECK(plan(s.view(), default_gripper(), nan_mu, *st, res.get()) == Status::kInvalidArgument);
  CHECK(res->pool_size == 0);
  CHECK(res->tested == 0);
  SUBCASE("a candidate's error names that candidate, and the pool is back in pool order") {
    // Candidates are evaluated nearest the centre of gravity first; an error
    // in the contact search (here a bad normal_k) must name the pool index of
    // the candidate that raised it, and leave the storage's pool in order.
    sgtest::Rng rng(5);
    const sgtest::Cloud bar = sgtest::cylinder_surface(rng, 4000, Real(0.02), Real(0.3));
    PlanParams bad = p;
    bad.slice.normal_k = 1;
    CHECK(plan(bar.view(), default_gripper(), bad, *st, res.get()) == Status::kInvalidArgument);
    REQUIRE(res->pool_size > 1);
    CHECK(res->tested == 0);
    REQUIRE(res->failed_candidate != PlanResult::kNoCandidate);
    CHECK(res->failed_candidate < res->pool_size);
    // The first candidate evaluated is the one whose approach line passes
    // nearest the centre of gravity (ties by index): find it independently.
    std::size_t want = 0;
    Real best = std::numeric_limits<Real>::max();
    for (std::size_t i = 0; i < res->pool_size; ++i) {
      CHECK(st->pool[i].index == i);
      const Vec3 a = st->pool[i].start.R.col(2);
      const Vec3 v = res->cog - st->pool[i].start.t;
      const Real off = (v - v.dot(a) * a).norm();
      if (off < best) {
        best = off;
        want = i;
      }
    }
    CHECK(res->failed_candidate == want);
    REQUIRE(plan(bar.view(), default_gripper(), p, *st, res.get()) == Status::kOk);
    CHECK(res->failed_candidate == PlanResult::kNoCandidate);
  }
  SUBCASE("a centre of gravity given by the caller moves d") {
    p.use_cog_override = true;
    p.cog_override = Vec3(0.02, 0, 0);
    REQUIRE(plan(s.view(), default_gripper(), p, *st, res.get()) == Status::kOk);
    CHECK(res->cog == p.cog_override);
    CHECK(res->rho == doctest::Approx(0.06).epsilon(1e-3));
  }
}

TEST_CASE("plan: a grasp cache smaller than the pool falls back to one pass") {
  const sgtest::Cloud sphere = sgtest::fibonacci_sphere(4000, Real(0.04));
  auto small_cache = std::make_unique<PlannerStorage<12000, 6000, 1024, 40000, 50>>();
  auto full_cache = std::make_unique<PlannerStorage<12000, 6000, 1024, 40000, 1024>>();
  auto a = std::make_unique<PlanResult>();
  auto b = std::make_unique<PlanResult>();
  PlanParams p;
  REQUIRE(plan(sphere.view(true), default_gripper(), p, *small_cache, a.get()) == Status::kOk);
  REQUIRE(plan(sphere.view(true), default_gripper(), p, *full_cache, b.get()) == Status::kOk);
  REQUIRE(a->pool_size > 50);
  CHECK_FALSE(a->two_pass);
  CHECK(b->two_pass);
  sgtest::check_same_plan(*a, *b);
  // exact_quality always runs the single, exact pass.
  p.exact_quality = true;
  REQUIRE(plan(sphere.view(true), default_gripper(), p, *full_cache, b.get()) == Status::kOk);
  CHECK_FALSE(b->two_pass);
  CHECK(b->quality_shortcuts == 0);
}

TEST_CASE("plan: two passes count a hull that overflows only when computed exactly") {
  // 800 facets hold the hulls that only decide force closure and found on
  // this sphere (measured: 300 hold none of them) but not every exact one: pass 2 must count those grasps as capacity errors and
  // rank only exact grasps.
  const sgtest::Cloud sphere = sgtest::fibonacci_sphere(4000, Real(0.04));
  auto st = std::make_unique<PlannerStorage<12000, 6000, 1024, 800, 1024>>();
  auto r = std::make_unique<PlanResult>();
  PlanParams p;
  REQUIRE(plan(sphere.view(true), default_gripper(), p, *st, r.get()) == Status::kOk);
  CHECK(r->two_pass);
  CHECK(r->hull_capacity_errors > 0);
  CHECK(r->hull_capacity_errors < r->contacts.both_fingers);
  CHECK(r->num_best == p.best_k);
  CHECK(r->evaluated + r->hull_capacity_errors + r->hull_failures == r->contacts.both_fingers);
  CHECK(r->found <= r->force_closure);
  CHECK(r->force_closure <= r->evaluated);
  MESSAGE(r->hull_capacity_errors << " capacity errors, " << r->num_best << " ranked");
  for (std::size_t k = 0; k < r->num_best; ++k) CHECK(r->best[k].quality.epsilon_exact);
}
