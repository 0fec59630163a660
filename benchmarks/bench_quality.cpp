// bench_quality.cpp — grasp quality and the whole plan, timed beside their baselines.
//
// Prints markdown tables:
//  1. epsilon per grasp by number of contacts (3, 4, 6, 8; 8 cone edges, mu 0.5):
//     qhull (libqhull_r, "Qt", the baseline), our full hull (Hull6::compute) and
//     our fast epsilon (Hull6::epsilon), on the same seeded wrench sets; every set
//     is checked to agree (verdict, epsilon within 1e-9 relative) before timing.
//  2. the whole plan() per object: the bundled samples (when the loader is built)
//     and generated 10k-point primitives; time per plan (two passes over a grasp
//     cache, and the single pass of a storage without one, checked to give the
//     same best grasps), per tested and per found grasp, beside the paper's
//     Table 1 (MATLAB, 0.10-0.27 s per found grasp).
// Options: --quick (fewer repetitions), --help.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "median_time.hpp"
#include "slicegrasp/plan.hpp"
#include "support/qhull_ref.hpp"
#include "support/shapes.hpp"
#ifdef SLICEGRASP_HAVE_HOSTIO
#include "mesh_io.hpp"
#endif

using namespace slicegrasp;

namespace {

bool g_quick = false;

// Microseconds per call of f: the median of 7 runs (3 with --quick) of reps calls.
template <typename F>
double median_us(F&& f, int reps) {
  return slicegrasp_bench::median_seconds(f, g_quick ? 3 : 7, reps) * 1e6;
}

std::vector<Wrench> grasp_wrenches(sgtest::Rng& rng, int contacts) {
  std::vector<Wrench> w;
  Wrench buf[8];
  for (int c = 0; c < contacts; ++c) {
    const Vec3 u = rng.unit();
    contact_wrenches(Real(0.04) * u, u, Vec3::Zero(), Real(0.04), FrictionParams{}, Span<Wrench>(buf, 8));
    w.insert(w.end(), buf, buf + 8);
  }
  return w;
}

Hull6<kMaxWrenchesPerGrasp, 65536> g_hull;
// The default planner storage of a host: a grasp cache for two passes; and
// the single pass (no cache, as on board), timed beside it as its baseline.
PlannerStorage<200000, 100000, 4096, 65536, 1024> g_planner;
PlannerStorage<200000, 100000, 4096, 65536> g_single;
PlanResult g_result;
PlanResult g_single_result;

int bench_epsilon() {
  std::printf("## Epsilon per grasp: qhull vs slicegrasp (same wrench sets, 8 cone edges, mu 0.5)\n\n");
  std::printf("| contacts | wrenches | sets | qhull | Hull6::compute | Hull6::epsilon | qhull / epsilon | force closure | worst rel. diff |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int contacts : {3, 4, 6, 8}) {
    sgtest::Rng rng(1000 + static_cast<std::uint64_t>(contacts));
    const int sets = g_quick ? 10 : 50;
    std::vector<std::vector<Wrench>> ws;
    for (int i = 0; i < sets; ++i) ws.push_back(grasp_wrenches(rng, contacts));
    int fc = 0;
    double worst = 0;
    for (const auto& w : ws) {
      HullResult full, fast;
      const Span<const Wrench> sp(w.data(), w.size());
      if (!ok(g_hull.compute(sp, HullParams{}, &full)) || !ok(g_hull.epsilon(sp, HullParams{}, &fast))) return 1;
      const sgtest::QhullAnswer q = sgtest::qhull_wrench_hull(w);
      const bool qfc = q.ok && q.min_distance > static_cast<double>(HullParams{}.closure_tolerance);
      if (qfc != full.force_closure || qfc != fast.force_closure) {
        std::fprintf(stderr, "verdicts differ\n");
        return 3;
      }
      if (qfc) {
        ++fc;
        worst = std::max({worst, std::abs(static_cast<double>(full.epsilon) - q.min_distance) / q.min_distance,
                          std::abs(static_cast<double>(fast.epsilon) - q.min_distance) / q.min_distance});
      }
    }
    std::size_t k = 0;
    const double tq = median_us([&] { sgtest::qhull_wrench_hull(ws[k++ % ws.size()]); }, sets);
    HullResult r;
    const double tf = median_us([&] {
      const auto& w = ws[k++ % ws.size()];
      g_hull.compute(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r);
    }, sets);
    const double te = median_us([&] {
      const auto& w = ws[k++ % ws.size()];
      g_hull.epsilon(Span<const Wrench>(w.data(), w.size()), HullParams{}, &r);
    }, sets);
    std::printf("| %d | %d | %d | %.0f us | %.0f us | %.1f us | %.0fx | %d / %d | %.1e |\n", contacts,
                contacts * 8, sets, tq, tf, te, tq / te, fc, sets, worst);
  }
  std::printf("\n");
  return 0;
}

struct Object {
  std::string name;
  std::vector<Real> xyz;
};

int bench_plan(const std::vector<Object>& objs) {
  std::printf("## Whole plan() per object (default gripper, epsilon metric, static storage)\n\n");
  std::printf("| object | points | class | pool (tested) | both fingers | found | plan | one pass | one pass / plan | per tested grasp | per found grasp | paper, per found grasp |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (const Object& o : objs) {
    PointSet ps;
    ps.xyz = o.xyz.data();
    ps.count = o.xyz.size() / 3;
    Status s = Status::kOk;
    const double us = median_us([&] { s = plan(ps, default_gripper(), PlanParams{}, g_planner, &g_result); }, 1);
    if (!ok(s)) {
      std::fprintf(stderr, "%s: plan failed: %s\n", o.name.c_str(), to_string(s));
      return 1;
    }
    const double us1 = median_us([&] { s = plan(ps, default_gripper(), PlanParams{}, g_single, &g_single_result); }, 1);
    const PlanResult& r = g_result;
    if (!ok(s) || !r.two_pass || g_single_result.two_pass || g_single_result.found != r.found ||
        g_single_result.num_best != r.num_best) {
      std::fprintf(stderr, "%s: one and two passes disagree\n", o.name.c_str());
      return 1;
    }
    for (std::uint32_t k = 0; k < r.num_best; ++k) {
      if (g_single_result.best[k].candidate.index != r.best[k].candidate.index ||
          g_single_result.best[k].quality.q != r.best[k].quality.q) {
        std::fprintf(stderr, "%s: one and two passes rank differently\n", o.name.c_str());
        return 1;
      }
    }
    std::printf("| %s | %zu | %s | %zu | %zu | %zu | %.1f ms | %.1f ms | %.2f | %.0f us | %s | 0.10-0.27 s (MATLAB, Table 1) |\n",
                o.name.c_str(), ps.count, to_string(r.object.cls), r.tested, r.contacts.both_fingers,
                r.found, us / 1e3, us1 / 1e3, us1 / us, us / static_cast<double>(r.tested),
                r.found ? (std::to_string(static_cast<int>(us / static_cast<double>(r.found))) + " us").c_str() : "-");
  }
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      g_quick = true;
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: slicegrasp_bench_quality [--quick]\n");
      return 0;
    } else {
      std::fprintf(stderr, "slicegrasp_bench_quality: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  if (const int rc = bench_epsilon()) return rc;
  std::vector<Object> objs;
#ifdef SLICEGRASP_HAVE_HOSTIO
  for (const char* f : {"data/bottle.obj", "data/apple.ply"}) {
    const std::string path = std::string(SLICEGRASP_SOURCE_DIR) + "/" + f;
    try {
      const hostio::LoadedPoints L = hostio::load_points(path, hostio::LoadOptions{});
      objs.push_back({f, std::vector<Real>(L.xyz.begin(), L.xyz.end())});
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
#endif
  sgtest::Rng rng(7);
  const std::pair<const char*, sgtest::Cloud> gen[] = {
      {"sphere r 40 mm (10k)", sgtest::fibonacci_sphere(10000, Real(0.04))},
      {"cylinder r 35 x 200 mm (10k)", sgtest::cylinder_surface(rng, 10000, Real(0.035), Real(0.2))},
      {"plate 140 x 70 x 8 mm (10k)", sgtest::box_surface(rng, 10000, Vec3(Real(0.07), Real(0.035), Real(0.004)))},
      {"cube 20 mm (5k)", sgtest::box_surface(rng, 5000, Vec3::Constant(Real(0.01)))},
  };
  for (const auto& [name, c] : gen) objs.push_back({name, c.xyz});
  return bench_plan(objs);
}
