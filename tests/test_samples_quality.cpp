// test_samples_quality.cpp — on the bundled sample objects, every candidate the
// planner evaluates gets the same force-closure verdict and epsilon from the core's
// fast epsilon, its full hull and qhull.
#include <doctest/doctest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "mesh_io.hpp"
#include "slicegrasp/plan.hpp"
#include "support/qhull_ref.hpp"
#include "support/same_plan.hpp"

using namespace slicegrasp;

TEST_CASE("samples: every evaluated candidate of the bundled objects agrees with qhull") {
  // SLICEGRASP_HULL_CASES (set low in sanitizer builds) caps the candidates per object.
  const char* env = std::getenv("SLICEGRASP_HULL_CASES");
  const std::size_t cap = env != nullptr ? static_cast<std::size_t>(std::atoi(env)) / 10 : 1000000;
  auto tree = std::make_unique<Octree<20000, 10000>>();
  auto hull = std::make_unique<Hull6<kMaxWrenchesPerGrasp, 65536>>();
  std::vector<GraspCandidate> pool(4096);
  for (const char* f : {"data/bottle.obj", "data/apple.ply"}) {
   for (std::uint32_t edges : {8u, 5u}) {  // 5 edges broke the bottle's hull before the joggle
    CAPTURE(f);
    CAPTURE(edges);
    FrictionParams fp;
    fp.cone_edges = edges;
    const hostio::LoadedPoints L = hostio::load_points(std::string(SLICEGRASP_SOURCE_DIR) + "/" + f);
    PointSet ps;
    ps.xyz = L.xyz.data();
    ps.count = L.count;
    const GripperModel g = default_gripper();
    ObjectFrame obj;
    REQUIRE(analyse_object(ps, g, ClassifierParams{}, &obj) == Status::kOk);
    REQUIRE(tree->build(ps) == Status::kOk);
    Real rho = 0;
    for (std::size_t i = 0; i < ps.count; ++i) rho = std::max(rho, (ps.point(i) - obj.centroid).norm());
    std::size_t n = 0;
    REQUIRE(generate_pool(obj, g, PoolParams{}, Span<GraspCandidate>(pool.data(), pool.size()), &n) == Status::kOk);
    std::size_t compared = 0, fc = 0, joggled = 0;
    for (std::size_t i = 0; i < n && compared < cap; ++i) {
      GraspContacts gc;
      REQUIRE(find_contacts(*tree, g, pool[i], SliceParams{}, &gc) == Status::kOk);
      if (gc.outcome != Outcome::kBothFingers) continue;
      std::vector<Wrench> w;
      Wrench buf[8];
      for (std::size_t k = 0; k < gc.num_contacts; ++k) {
        REQUIRE(contact_wrenches(gc.contacts[k].position, gc.contacts[k].normal, obj.centroid, rho, fp, Span<Wrench>(buf, 8)) == Status::kOk);
        w.insert(w.end(), buf, buf + edges);
      }
      HullResult full, fast;
      REQUIRE(hull->compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &full) == Status::kOk);
      REQUIRE(hull->epsilon(Span<const Wrench>(w.data(), w.size()), HullParams{}, &fast) == Status::kOk);
      const sgtest::QhullAnswer q = sgtest::qhull_wrench_hull(w);
      CAPTURE(i);
      ++compared;
      CHECK(fast.force_closure == full.force_closure);
      if (!q.ok) {
        CHECK(full.rank < 6);
        continue;
      }
      const bool qfc = q.min_distance > HullParams{}.closure_tolerance;
      CHECK(full.force_closure == qfc);
      if (qfc) {
        ++fc;
        // A joggled (recovered) hull is exact only to the size of the move.
        const double rel = (full.joggle > 0 || fast.joggle > 0) ? 1e-6 : 1e-9;
        joggled += full.joggle > 0 || fast.joggle > 0;
        CHECK(full.epsilon == doctest::Approx(q.min_distance).epsilon(rel));
        CHECK(fast.epsilon == doctest::Approx(q.min_distance).epsilon(rel));
        CHECK(full.volume == doctest::Approx(q.volume).epsilon(rel));
      }
    }
    MESSAGE(std::string(f) << ", " << edges << " cone edges: " << compared << " candidates compared with qhull, "
              << fc << " force closure, " << joggled << " recovered by a joggle");
    CHECK(compared > 0);
   }
  }
}

TEST_CASE("samples: one pass, two passes and exact quality plan the same grasps on the bundled objects") {
  auto single = std::make_unique<PlannerStorage<20000, 10000, 1024, 65536>>();
  auto cached = std::make_unique<PlannerStorage<20000, 10000, 1024, 65536, 1024>>();
  auto a = std::make_unique<PlanResult>();
  auto b = std::make_unique<PlanResult>();
  auto c = std::make_unique<PlanResult>();
  for (const char* f : {"data/bottle.obj", "data/apple.ply"}) {
    for (std::uint32_t edges : {8u, 5u}) {
      CAPTURE(f);
      CAPTURE(edges);
      const hostio::LoadedPoints L = hostio::load_points(std::string(SLICEGRASP_SOURCE_DIR) + "/" + f);
      PointSet ps;
      ps.xyz = L.xyz.data();
      ps.count = L.count;
      PlanParams p;
      p.quality.friction.cone_edges = edges;
      p.best_k = 8;
      REQUIRE(plan(ps, default_gripper(), p, *single, a.get()) == Status::kOk);
      REQUIRE(plan(ps, default_gripper(), p, *cached, b.get()) == Status::kOk);
      PlanParams exact = p;
      exact.exact_quality = true;
      REQUIRE(plan(ps, default_gripper(), exact, *cached, c.get()) == Status::kOk);
      CHECK_FALSE(a->two_pass);
      CHECK(b->two_pass);
      CHECK_FALSE(c->two_pass);
      REQUIRE(a->hull_capacity_errors + a->hull_failures == 0);  // else counts may differ (plan.hpp)
      for (const PlanResult* r : {b.get(), c.get()}) {
        CHECK(r->hull_capacity_errors + r->hull_failures == 0);
        sgtest::check_same_plan(*r, *a);
      }
      MESSAGE(std::string(f) << ", " << edges << " cone edges: " << a->found << " found; exact epsilon for "
                << a->evaluated - a->quality_shortcuts << " grasps in one pass, "
                << b->evaluated - b->quality_shortcuts << " in two");
    }
  }
}
