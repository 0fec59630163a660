// bench_refine.cpp — slicegrasp_bench_refine: the slicing contact search beside
// the mesh-collision closing it replaces (issue #5), and the refinement of the
// best grasps.
//
// For each object (generated meshes, and the bundled samples when the loader
// is built): plan() on the mesh's vertices gives the pool; then, on the same
// candidates in the same run,
//  * slicing: find_contacts() on the vertices' octree;
//  * baseline: close_on_mesh(), GraspIt!'s way: approach along the candidate's
//    direction with step + bisection, then close proximal-then-distal with step
//    + bisection, every pose checked by libccd (MPR) between the link solids
//    and the object's triangles, culled through an octree over the triangles;
// time per candidate (median of the runs over the whole pool), the ratio, how
// many candidates give contacts on both fingers in each, and how often the two
// methods' four joint angles all agree within 2 degrees (of the candidates
// where both give both fingers). Last, refine_plan() of the best 5: time per
// refined grasp and the largest |refined - slice| angle.
// Options: --quick (fewer runs), --help. Prints markdown on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "median_time.hpp"
#include "slicegrasp/plan.hpp"
#include "slicegrasp/refine.hpp"
#include "support/meshes.hpp"
#ifdef SLICEGRASP_HAVE_HOSTIO
#include "io/pointcloud.hpp"
#include "mesh_io.hpp"
#endif

using namespace slicegrasp;

namespace {

bool g_quick = false;
constexpr double kPi = 3.141592653589793;

PlannerStorage<200000, 100000, 4096, 65536, 1024> g_planner;
PlanResult g_plan;
CollisionObject<400000, 200000> g_object;
CullStorage<400000> g_cull;
std::vector<GraspContacts> g_slice, g_base;
RefinedGrasp g_refined[5];

// Seconds per call of f: the median of 3 runs (1 with --quick).
template <typename F>
double median_s(F&& f) {
  return slicegrasp_bench::median_seconds(f, g_quick ? 1 : 3);
}

void check(Status s, const char* what) {
  if (!ok(s)) {
    std::fprintf(stderr, "bench_refine: %s failed: %s\n", what, to_string(s));
    std::exit(1);
  }
}

struct Row {
  std::string name;
  std::size_t points = 0, triangles = 0, candidates = 0;
  double slice_us = 0, base_us = 0;
  std::size_t slice_both = 0, base_both = 0, both = 0, agree = 0;
  double refine_us = 0, refine_delta_deg = 0;
  std::size_t refined = 0;
  // The same two searches on the pool's two kinds of candidate, timed apart:
  // [0] advancing (and 3-D small) candidates, [1] pinch twins (pool.hpp),
  // which start at their standoff, so the mesh closing has no approach.
  std::size_t kind_n[2] = {0, 0};
  double kind_slice_us[2] = {0, 0}, kind_base_us[2] = {0, 0};
};

// `points`: what the planner sees (the mesh's distinct vertices); `m`: the
// collision mesh.
// A point cloud (no triangles in `m`) closes on spheres of kPointRadius.
constexpr Real kPointRadius = Real(0.0005);

Row run(const std::string& name, const sgtest::Mesh& m, const PointSet& points) {
  Row row;
  row.name = name;
  row.points = points.count;
  row.triangles = m.idx.size() / 3;  // 0: a cloud
  const GripperModel g = default_gripper();
  PlanParams pp;
  check(plan(points, g, pp, g_planner, &g_plan), "plan");
  if (m.idx.empty()) {
    check(g_object.build_points(g_planner.octree, kPointRadius), "build_points");
  } else {
    check(g_object.build_mesh(m.view()), "build_mesh");
  }
  const std::size_t n = g_plan.pool_size;
  row.candidates = n;
  g_slice.assign(n, GraspContacts{});
  g_base.assign(n, GraspContacts{});
  const OctreeBase& tree = g_planner.octree;  // plan() built it on the vertices
  const RefineParams rp;
  const double ts = median_s([&] {
    for (std::size_t i = 0; i < n; ++i) check(find_contacts(tree, g, g_planner.pool[i], pp.slice, &g_slice[i]), "slice");
  });
  std::uint64_t calls = 0;
  const double tb = median_s([&] {
    calls = 0;
    for (std::size_t i = 0; i < n; ++i) {
      RefineReport rep;
      check(close_on_mesh(g_object, g, g_planner.pool[i], rp, g_cull, &g_base[i], &rep), "close_on_mesh");
      calls += rep.ccd_calls;
    }
  });
  row.slice_us = ts / static_cast<double>(n) * 1e6;
  row.base_us = tb / static_cast<double>(n) * 1e6;
  for (int kind = 0; kind < 2; ++kind) {
    std::vector<std::size_t> ids;
    for (std::size_t i = 0; i < n; ++i) {
      if (g_planner.pool[i].pinch_twin == (kind == 1)) ids.push_back(i);
    }
    row.kind_n[kind] = ids.size();
    if (ids.empty()) continue;
    GraspContacts gc;
    const double ks = median_s([&] {
      for (const std::size_t i : ids) check(find_contacts(tree, g, g_planner.pool[i], pp.slice, &gc), "slice");
    });
    const double kb = median_s([&] {
      for (const std::size_t i : ids) {
        RefineReport rep;
        check(close_on_mesh(g_object, g, g_planner.pool[i], rp, g_cull, &gc, &rep), "close_on_mesh");
      }
    });
    row.kind_slice_us[kind] = ks / static_cast<double>(ids.size()) * 1e6;
    row.kind_base_us[kind] = kb / static_cast<double>(ids.size()) * 1e6;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const bool a = g_slice[i].outcome == Outcome::kBothFingers, b = g_base[i].outcome == Outcome::kBothFingers;
    row.slice_both += a ? 1 : 0;
    row.base_both += b ? 1 : 0;
    if (!(a && b)) continue;
    ++row.both;
    bool same = true;
    for (int f = 0; f < 2; ++f)
      for (int j = 0; j < 2; ++j)
        same = same && std::abs(g_slice[i].theta[f][j] - g_base[i].theta[f][j]) <= Real(2 * kPi / 180);
    row.agree += same ? 1 : 0;
  }
  std::size_t k = 0;
  const double tr = median_s([&] {
    check(refine_plan(g_object, g, pp, g_plan, rp, EncoderCalibration{}, g_planner, g_cull,
                      Span<RefinedGrasp>(g_refined, 5), &k),
          "refine_plan");
  });
  row.refined = k;
  row.refine_us = k > 0 ? tr / static_cast<double>(k) * 1e6 : 0;
  for (std::size_t i = 0; i < k; ++i)
    row.refine_delta_deg = std::max(row.refine_delta_deg, double(g_refined[i].report.max_abs_delta) * 180 / kPi);
  std::fprintf(stderr, "  %s: %zu candidates, %llu libccd calls per pool\n", name.c_str(), n,
               static_cast<unsigned long long>(calls));
  return row;
}

#ifdef SLICEGRASP_HAVE_HOSTIO
// A bundled sample as an indexed mesh (its triangle soup, one vertex per corner).
bool load_sample(const std::string& path, sgtest::Mesh* m, std::vector<Real>* points,
                 std::vector<Real>* normals) {
  if (!std::ifstream(path)) return false;  // a sample this checkout does not have
  try {
    hostio::LoadOptions o;
    o.triangles = true;
    const hostio::LoadedPoints lp = hostio::load_object(path, o);
    points->assign(lp.xyz.begin(), lp.xyz.end());
    normals->assign(lp.normals.begin(), lp.normals.end());
    if (lp.triangles.empty()) return true;  // a point cloud: spheres around its points
    m->xyz.assign(lp.triangles.begin(), lp.triangles.end());
    m->idx.resize(lp.triangles.size() / 3);
    for (std::size_t i = 0; i < m->idx.size(); ++i) m->idx[i] = static_cast<std::uint32_t>(i);
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_refine: %s\n", e.what());
    return false;
  }
}
#endif

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      g_quick = true;
    } else {
      std::printf("usage: slicegrasp_bench_refine [--quick]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  struct Object {
    std::string name;
    sgtest::Mesh mesh;
    std::vector<Real> points;  // distinct vertices; empty: the mesh's own
    std::vector<Real> normals;  // the file's normals, when it has them
  };
  std::vector<Object> objects;
  objects.push_back({"cylinder r30 L200 (mesh 96x40)", sgtest::cylinder_y(Real(0.03), Real(0.1), Vec3::Zero(), 96, 40), {}, {}});
  objects.push_back({"sphere r45 (UV 40x80)", sgtest::uv_sphere(Real(0.045), Vec3::Zero(), 40, 80), {}, {}});
  {
    // a phone-like slab, its faces subdivided so the slice model has vertices
    sgtest::Mesh box;
    const int nx = 14, ny = 28, nz = 2;
    const Vec3 h(Real(0.035), Real(0.07), Real(0.004));
    auto grid = [&](int axis, Real sign) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int nu = u == 0 ? nx : (u == 1 ? ny : nz), nv = v == 0 ? nx : (v == 1 ? ny : nz);
      const std::uint32_t base = static_cast<std::uint32_t>(box.vertices());
      for (int a = 0; a <= nu; ++a)
        for (int b = 0; b <= nv; ++b) {
          Vec3 p;
          p[axis] = sign * h[axis];
          p[u] = -h[u] + 2 * h[u] * static_cast<Real>(a) / static_cast<Real>(nu);
          p[v] = -h[v] + 2 * h[v] * static_cast<Real>(b) / static_cast<Real>(nv);
          box.add(p);
        }
      for (int a = 0; a < nu; ++a)
        for (int b = 0; b < nv; ++b) {
          const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(i * (nv + 1) + j); };
          box.tri(at(a, b), at(a + 1, b), at(a + 1, b + 1));
          box.tri(at(a, b), at(a + 1, b + 1), at(a, b + 1));
        }
    };
    for (int axis = 0; axis < 3; ++axis) {
      grid(axis, 1);
      grid(axis, -1);
    }
    objects.push_back({"phone 70x140x8 (gridded box)", std::move(box), {}, {}});
  }
#ifdef SLICEGRASP_HAVE_HOSTIO
  for (const char* f : {"bottle.obj", "apple.ply", "mug.ply", "phone.ply", "toy_car.ply", "horse.ply"}) {
    Object o;
    o.name = std::string("data/") + f;
    if (load_sample(std::string(SLICEGRASP_SOURCE_DIR) + "/data/" + f, &o.mesh, &o.points, &o.normals)) objects.push_back(std::move(o));
  }
#endif
  std::vector<Row> rows;
  for (const auto& o : objects) {
    std::fprintf(stderr, "bench_refine: %s ...\n", o.name.c_str());
    PointSet ps = o.mesh.points();
    if (!o.points.empty()) {
      ps.xyz = o.points.data();
      ps.count = o.points.size() / 3;
      if (o.normals.size() == o.points.size()) ps.normals = o.normals.data();
    }
    rows.push_back(run(o.name, o.mesh, ps));
  }
  std::printf("## Slicing search vs mesh-collision closing (same candidates, same run)\n\n");
  std::printf("| object | vertices | triangles | candidates | slicing us/cand | mesh closing us/cand | ratio | "
              "both fingers (slice / mesh) | angles within 2 deg | refine us/grasp | max refine delta |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  bool all = true;
  for (const Row& r : rows) {
    const double ratio = r.base_us / r.slice_us;
    all = all && ratio >= 50;
    const std::string tri = r.triangles ? std::to_string(r.triangles) : std::string("cloud: spheres r 0.5 mm");
    std::printf("| %s | %zu | %s | %zu | %.1f | %.0f | %.0fx | %zu / %zu | %zu of %zu (%.0f%%) | %.0f | %.2f deg |\n",
                r.name.c_str(), r.points, tri.c_str(), r.candidates, r.slice_us, r.base_us, ratio, r.slice_both,
                r.base_both, r.agree, r.both, r.both ? 100.0 * double(r.agree) / double(r.both) : 0.0, r.refine_us,
                r.refine_delta_deg);
  }
  bool all_samplers = true;  // the samplers' candidates alone (the pool before the pinch twins)
  for (const Row& r : rows) all_samplers = all_samplers && r.kind_base_us[0] / r.kind_slice_us[0] >= 50;
  std::printf("\nTarget (issue #5): slicing at least 50x faster than the mesh-collision baseline on every "
              "object: %s on the whole pools; %s on the samplers' candidates without the pinch twins.\n",
              all ? "met" : "NOT met", all_samplers ? "met" : "NOT met");
  std::printf("\n## The same, by kind of candidate (pinch twins start at their standoff: no approach)\n\n");
  std::printf("| object | advancing / 3-D small | slicing us/cand | mesh closing us/cand | ratio | pinch twins | "
              "slicing us/cand | mesh closing us/cand | ratio |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    std::printf("| %s |", r.name.c_str());
    for (int kind = 0; kind < 2; ++kind) {
      if (r.kind_n[kind] == 0) {
        std::printf(" 0 | - | - | - |");
      } else {
        std::printf(" %zu | %.1f | %.0f | %.0fx |", r.kind_n[kind], r.kind_slice_us[kind], r.kind_base_us[kind],
                    r.kind_base_us[kind] / r.kind_slice_us[kind]);
      }
    }
    std::printf("\n");
  }
  return 0;
}
