// test_zero_heap.cpp — the core never allocates.
//
// Global operator new/delete (every form) and, outside sanitizer builds, glibc's
// malloc/calloc/realloc/free/aligned_alloc are replaced by counting versions.
// Eigen's EIGEN_RUNTIME_NO_MALLOC check is switched on around the measured
// region, so any Eigen heap use also fails. The counters are proven live first.
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "slicegrasp/complete.hpp"
#include "slicegrasp/normals.hpp"
#include "slicegrasp/plan.hpp"
#include "slicegrasp/slicing.hpp"
#include "support/shapes.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SG_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SG_COUNT_MALLOC 0
#endif
#endif
#ifndef SG_COUNT_MALLOC
#define SG_COUNT_MALLOC 1
#endif

namespace {
std::atomic<long> g_allocs{0};
}

void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocs;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return operator new(n, std::nothrow); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocs;
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(a), (n + static_cast<std::size_t>(a) - 1) / static_cast<std::size_t>(a) * static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#if SG_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  ++g_allocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  ++g_allocs;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  ++g_allocs;
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  ++g_allocs;
  return __libc_memalign(a, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

using namespace slicegrasp;

namespace {

// Everything the planner touches lives in static storage, as on a microcontroller.
Octree<20000, 10000> g_tree;
GraspCandidate g_pool[2000];
GraspContacts g_results[2000];
Real g_normals[3 * 20000];
PlannerStorage<20000, 10000, 2000, 40000> g_planner;
PlannerStorage<20000, 10000, 2000, 40000, 2000> g_cached;  // the two-pass plan
PlanResult g_plan;

struct Region {
  long before;
  Region() : before(g_allocs.load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~Region() { Eigen::internal::set_is_malloc_allowed(true); }
  long count() const { return g_allocs.load() - before; }
};

void plan_without_heap(const sgtest::Cloud& c, bool with_normals, PoolSummary* sum, long* allocs) {
  const GripperModel g = default_gripper();
  Region r;
  const PointSet ps = c.view(with_normals);
  Status s = g_tree.build(ps);
  ObjectFrame f;
  if (ok(s)) s = analyse_object(ps, g, ClassifierParams{}, &f);
  std::size_t n = 0;
  if (ok(s)) s = generate_pool(f, g, PoolParams{}, Span<GraspCandidate>(g_pool), &n);
  if (ok(s)) {
    s = find_contacts_for_pool(g_tree, g, Span<const GraspCandidate>(g_pool, n), SliceParams{},
                               Span<GraspContacts>(g_results), sum);
  }
  NormalParams np;
  np.reference = f.centroid;
  if (ok(s)) s = estimate_normals(g_tree, np, Span<Real>(g_normals, 3 * c.size()));
  *allocs = r.count();
  REQUIRE(s == Status::kOk);
}

}  // namespace

TEST_CASE("zero heap: the counters see allocations (the test can fail)") {
  const long before = g_allocs.load();
  auto p = std::make_unique<int>(3);
  CHECK(g_allocs.load() - before >= 1);
#if SG_COUNT_MALLOC
  void* volatile m = std::malloc(16);
  CHECK(g_allocs.load() - before >= 2);
  std::free(m);
#endif
}

TEST_CASE("zero heap: octree, classification, pool, contact search and normals allocate nothing") {
  sgtest::Rng rng(11);
  const sgtest::Cloud objects[] = {
      sgtest::fibonacci_sphere(10000, Real(0.045)),                     // 3-D large
      sgtest::cylinder_surface(rng, 10000, Real(0.03), Real(0.2)),      // 1-D
      sgtest::box_surface(rng, 10000, Vec3(0.07, 0.035, 0.004)),        // 2-D
      sgtest::box_surface(rng, 5000, Vec3::Constant(0.01)),             // 3-D small
  };
  for (const auto& c : objects) {
    for (bool normals : {true, false}) {
      PoolSummary sum;
      long allocs = -1;
      plan_without_heap(c, normals, &sum, &allocs);
      CAPTURE(normals);
      CHECK(allocs == 0);
      CHECK(sum.candidates > 0);
      CHECK(sum.both_fingers > 0);  // the search did real work
    }
  }
}

namespace {
BoxCompletionStorage<20000, 2000> g_box_storage;
Real g_box_xyz[3 * 20000], g_box_normals[3 * 20000];
}  // namespace

TEST_CASE("zero heap: box completion (analysis and the hidden faces' points) allocates nothing") {
  // One view of a 60 x 40 x 100 mm box from a corner: the +x, +y and +z faces.
  sgtest::Rng rng(17);
  sgtest::Cloud view;
  const Vec3 h(0.03, 0.02, 0.05);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 2500; ++i) {
      Vec3 p = rng.in_box(-h, h);
      p[k] = h[k];
      view.add(p, Vec3::Unit(k));
    }
  }
  BoxCompletion box;
  Status s = Status::kOk;
  long allocs = -1;
  {
    Region r;
    s = analyse_box_scan(view.view(true), Vec3(0.3, 0.2, 0.25), BoxCompletionParams{}, g_box_storage.workspace(),
                         &box);
    if (ok(s)) s = write_box_faces(box, g_box_xyz, g_box_normals, 20000);
    allocs = r.count();
  }
  REQUIRE(s == Status::kOk);
  CHECK(box.verdict == BoxVerdict::kComplete);  // the analysis did real work
  CHECK(box.points_to_add > 1000);
  CHECK(allocs == 0);
}

namespace {
Octree<100000, 50000> g_big_tree;
}  // namespace

TEST_CASE("zero heap: octree builds of 65,536 points and more allocate nothing") {
  // From 65,536 points the build sorts the codes' upper bits only, in two
  // passes, and nodes at depth 7 or deeper partition their own slots: a
  // 100k-point sphere, and a dense clump in a sparse cube that reaches depth
  // 10 (the clump spans about 5 finest cells, of 0.1 mm, per axis).
  sgtest::Rng rng(13);
  sgtest::Cloud clump;
  for (int i = 0; i < 60000; ++i) clump.add(rng.in_box(Vec3::Constant(0.01), Vec3::Constant(Real(0.0105))));
  for (int i = 0; i < 10000; ++i) clump.add(rng.in_box(Vec3::Constant(-0.05), Vec3::Constant(0.05)));
  const sgtest::Cloud clouds[] = {sgtest::fibonacci_sphere(100000, Real(0.05)), clump};
  for (const auto& c : clouds) {
    long allocs = -1;
    Status s;
    {
      Region r;
      s = g_big_tree.build(c.view());
      allocs = r.count();
    }
    REQUIRE(s == Status::kOk);
    CHECK(allocs == 0);
  }
  CHECK(g_big_tree.stats().max_depth == kOctreeMaxDepth);  // the clump
}

TEST_CASE("zero heap: plan() with quality (epsilon and volume metrics, one and two passes) allocates nothing") {
  sgtest::Rng rng(12);
  const sgtest::Cloud objects[] = {
      sgtest::cylinder_surface(rng, 10000, Real(0.03), Real(0.2)),
      sgtest::box_surface(rng, 10000, Vec3(0.07, 0.035, 0.004)),
      sgtest::box_surface(rng, 5000, Vec3::Constant(0.01)),
  };
  for (const auto& c : objects) {
    for (QualityMetric m : {QualityMetric::kEpsilon, QualityMetric::kVolume}) {
      for (ContactModel cm : {ContactModel::kPointWithFriction, ContactModel::kSoftFinger}) {
        for (PlannerScratch* st : {static_cast<PlannerScratch*>(&g_planner),
                                   static_cast<PlannerScratch*>(&g_cached)}) {
          PlanParams p;
          p.quality.metric = m;
          p.quality.friction.model = cm;
          long allocs = -1;
          Status s;
          {
            Region r;
            s = plan(c.view(false), default_gripper(), p, *st, &g_plan);
            allocs = r.count();
          }
          REQUIRE(s == Status::kOk);
          CHECK(allocs == 0);
          CHECK(g_plan.two_pass == (st == &g_cached));
          CHECK(g_plan.evaluated > 0);  // the quality stage really ran
          CHECK(g_plan.num_best > 0);
        }
      }
    }
  }
}

#if defined(SLICEGRASP_HAS_REFINE) && SLICEGRASP_HAS_REFINE
#include "slicegrasp/refine.hpp"
#include "slicegrasp/tendon.hpp"
#include "support/meshes.hpp"
#include <ccd/ccd.h>

#if SG_COUNT_MALLOC
namespace {
void unit_cube_support(const void* obj, const ccd_vec3_t* d, ccd_vec3_t* v) {
  const double o = *static_cast<const double*>(obj);
  ccdVec3Set(v, o + (ccdVec3X(d) >= 0 ? 1 : -1), ccdVec3Y(d) >= 0 ? 1 : -1, ccdVec3Z(d) >= 0 ? 1 : -1);
}
}  // namespace

TEST_CASE("zero heap: the counters see libccd's own allocations (EPA), so they would see refinement's") {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = unit_cube_support;
  ccd.support2 = unit_cube_support;
  const double a = 0, b = 0.5;  // two overlapping cubes
  ccd_real_t depth;
  ccd_vec3_t dir, pos;
  const long before = g_allocs.load();
  CHECK(ccdGJKPenetration(&a, &b, &ccd, &depth, &dir, &pos) == 0);
  CHECK(g_allocs.load() - before >= 1);
}
#endif

namespace {
CollisionObject<20000, 10000> g_object;
CullStorage<20000> g_cull;
Octree<20000, 10000> g_mesh_points;
}  // namespace

TEST_CASE("zero heap: mesh refinement, the collision baseline and the tendon command allocate nothing") {
  // libccd's malloc calls would be counted too (the counting malloc replaces glibc's).
  const sgtest::Mesh meshes[] = {
      sgtest::cylinder_y(Real(0.03), Real(0.1), Vec3(0.005, 0, 0.01), 96, 20),
      sgtest::uv_sphere(Real(0.045), Vec3::Zero(), 30, 60),
  };
  for (const auto& m : meshes) {
    PlanParams pp;
    pp.best_k = 5;
    REQUIRE(plan(m.points(), default_gripper(), pp, g_planner, &g_plan) == Status::kOk);
    REQUIRE(g_plan.num_best > 0);
    for (bool cloud : {false, true}) {
      CAPTURE(cloud);
      long allocs = -1;
      std::uint32_t calls = 0, both = 0;
      Status s = Status::kOk;
      {
        Region r;
        if (cloud) {
          s = g_mesh_points.build(m.points());
          if (ok(s)) s = g_object.build_points(g_mesh_points, Real(0.0005));
        } else {
          s = g_object.build_mesh(m.view());
        }
        for (std::uint32_t i = 0; ok(s) && i < g_plan.num_best; ++i) {
          GraspContacts out;
          RefineReport rep;
          s = refine_grasp(g_object, default_gripper(), g_plan.best[i].contacts, RefineParams{}, g_cull,
                           &out, &rep);
          calls += rep.ccd_calls;
          both += out.outcome == Outcome::kBothFingers ? 1u : 0u;
          TendonCommand tc;
          if (ok(s) && out.outcome == Outcome::kBothFingers) {
            s = tendon_command(default_gripper(), out.theta, EncoderCalibration{}, &tc);
          }
          if (ok(s)) {
            s = close_on_mesh(g_object, default_gripper(), g_plan.best[i].candidate, RefineParams{}, g_cull,
                              &out, &rep);
            calls += rep.ccd_calls;
          }
        }
        RefinedGrasp refined[5];
        std::size_t nr = 0;
        if (ok(s)) {
          s = refine_plan(g_object, default_gripper(), pp, g_plan, RefineParams{}, EncoderCalibration{},
                          g_planner, g_cull, Span<RefinedGrasp>(refined, 5), &nr);
        }
        allocs = r.count();
        CHECK(nr == g_plan.num_best);
      }
      REQUIRE(s == Status::kOk);
      CHECK(allocs == 0);
      CHECK(calls > 100);  // libccd really ran
      CHECK(both > 0);
    }
  }
}
#endif
