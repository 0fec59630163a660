// test_scan.cpp — host.scan: the simulated depth view (host_tools/scan.hpp)
// and planning on it, for a sampled sphere (r 40 mm) and a capped cylinder
// (r 35 mm, 120 mm tall), both written here as OBJ meshes:
//   * geometry: with no noise every return lies on the mesh (between the
//     inscribed and the true radius) and on the side that faces the camera
//     (self-occlusion); with noise the same seed gives the same cloud;
//   * planning: plan() on the scan (normals estimated toward the camera)
//     finds force-closure grasps; the best scan grasp, run again through the
//     contact search and the quality on the FULL mesh, is force closure; its
//     Q is reported next to the full mesh's best (docs/scan.md has the ratio);
//   * the command line: `slicegrasp scan` writes a PCD that `plan` reads;
//   * host.scan.complete: a box seen once gets its hidden faces
//     (complete.hpp): the frame against the box's axes, every added point
//     against the box's surface (closed form), the hidden faces covered;
//     most of the completed scan's best grasps force closure on the full
//     mesh; a sphere, a cylinder and a box seen face-on left as they are.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "complete.hpp"
#include "io/pointcloud.hpp"
#include "prepare.hpp"
#include "scan.hpp"
#include "slicegrasp/plan.hpp"
#include "support/cli_run.hpp"

namespace fs = std::filesystem;
namespace sg = slicegrasp;
namespace hio = slicegrasp::hostio;

namespace {

constexpr double kPi = 3.14159265358979323846;

using Storage = sg::PlannerStorage<100000, 100000, 2048, 65536>;
Storage& storage() {
  static Storage s;
  return s;
}
sg::PlanResult& result_a() {
  static sg::PlanResult r;
  return r;
}
sg::PlanResult& result_b() {
  static sg::PlanResult r;
  return r;
}

// A UV sphere of radius r: `rings` latitude rings, `seg` vertices each, poles.
std::string sphere_obj(double r, int rings, int seg) {
  std::string s;
  s += "v 0 0 " + std::to_string(-r) + "\n";
  for (int i = 1; i <= rings; ++i) {
    const double ph = kPi * i / (rings + 1);
    for (int j = 0; j < seg; ++j) {
      const double th = 2 * kPi * j / seg;
      s += "v " + std::to_string(r * std::sin(ph) * std::cos(th)) + " " +
           std::to_string(r * std::sin(ph) * std::sin(th)) + " " + std::to_string(-r * std::cos(ph)) + "\n";
    }
  }
  s += "v 0 0 " + std::to_string(r) + "\n";
  const int north = 1 + rings * seg + 1;
  const auto at = [&](int i, int j) { return 2 + (i - 1) * seg + (j % seg); };  // 1-based OBJ
  for (int j = 0; j < seg; ++j) s += "f 1 " + std::to_string(at(1, j + 1)) + " " + std::to_string(at(1, j)) + "\n";
  for (int i = 1; i < rings; ++i) {
    for (int j = 0; j < seg; ++j) {
      s += "f " + std::to_string(at(i, j)) + " " + std::to_string(at(i, j + 1)) + " " + std::to_string(at(i + 1, j + 1)) + "\n";
      s += "f " + std::to_string(at(i, j)) + " " + std::to_string(at(i + 1, j + 1)) + " " + std::to_string(at(i + 1, j)) + "\n";
    }
  }
  for (int j = 0; j < seg; ++j) {
    s += "f " + std::to_string(north) + " " + std::to_string(at(rings, j)) + " " + std::to_string(at(rings, j + 1)) + "\n";
  }
  return s;
}

// A capped cylinder about z from 0 to h: side rings every `dz`, `seg` per ring,
// caps of concentric rings `dr` apart (same segment count) and a centre.
std::string cylinder_obj(double r, double h, double dz, double dr, int seg) {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
  const auto ring = [&](double rr, double z) {
    const int start = static_cast<int>(v.size());
    for (int j = 0; j < seg; ++j) {
      const double th = 2 * kPi * j / seg;
      v.push_back({rr * std::cos(th), rr * std::sin(th), z});
    }
    return start;
  };
  const auto band = [&](int a, int b, bool flip) {
    for (int j = 0; j < seg; ++j) {
      const int a0 = a + j, a1 = a + (j + 1) % seg, b0 = b + j, b1 = b + (j + 1) % seg;
      if (!flip) {
        f.push_back({a0, a1, b1});
        f.push_back({a0, b1, b0});
      } else {
        f.push_back({a0, b1, a1});
        f.push_back({a0, b0, b1});
      }
    }
  };
  const int nz = static_cast<int>(std::round(h / dz));
  int prev = ring(r, 0);
  const int bottom = prev;
  for (int k = 1; k <= nz; ++k) {
    const int cur = ring(r, h * k / nz);
    band(prev, cur, false);
    prev = cur;
  }
  const int top = prev;
  const int nr = static_cast<int>(std::round(r / dr));
  for (const bool up : {false, true}) {
    int outer = up ? top : bottom;
    const double z = up ? h : 0;
    for (int k = nr - 1; k >= 1; --k) {
      const int inner = ring(r * k / nr, z);
      band(outer, inner, !up);
      outer = inner;
    }
    const int c = static_cast<int>(v.size());
    v.push_back({0, 0, z});
    for (int j = 0; j < seg; ++j) {
      if (up) f.push_back({c, outer + j, outer + (j + 1) % seg});
      else f.push_back({c, outer + (j + 1) % seg, outer + j});
    }
  }
  std::string s;
  for (const auto& p : v) s += "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  for (const auto& t : f) s += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  return s;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("slicegrasp_scan_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

struct Compare {
  double q_full_best = 0, q_scan_on_full = 0, q_scan_on_scan = 0;
  std::size_t scan_points = 0, full_points = 0;
  bool force_closure = false;
};

// Plans the full mesh's points (no normals) with the default gripper and
// parameters into result_a().
sg::PlanResult& plan_full_mesh(const hio::LoadedPoints& full) {
  const sg::PointSet fp{full.xyz.data(), nullptr, full.count, 3};
  sg::PlanResult& rf = result_a();
  REQUIRE(sg::ok(sg::plan(fp, sg::default_gripper(), sg::PlanParams{}, storage(), &rf)));
  REQUIRE(rf.num_best > 0);
  return rf;
}

// Plans the full mesh and its scan, then evaluates the best scan grasp on the full mesh.
Compare scan_and_compare(const std::string& mesh, const hio::ScanView& view) {
  Compare out;
  const hio::LoadedPoints full = hio::load_object(mesh);
  REQUIRE(!full.triangles.empty());
  out.full_points = full.count;
  const sg::GripperModel g = sg::default_gripper();
  const sg::PlanParams params;
  const sg::PointSet fp{full.xyz.data(), nullptr, full.count, 3};
  const sg::PlanResult& rf = plan_full_mesh(full);
  out.q_full_best = static_cast<double>(rf.best[0].quality.q);

  const hio::ScanResult sc = hio::simulate_scan(full.triangles, view);
  hio::LoadedPoints scan;
  scan.xyz = sc.xyz;
  scan.count = sc.xyz.size() / 3;
  scan.point_cloud = true;
  REQUIRE(scan.count > 1000);
  out.scan_points = scan.count;
  hio::estimate_cloud_normals(scan, storage().octree, view.eye);
  const sg::PointSet sp{scan.xyz.data(), scan.normals.data(), scan.count, 3};
  sg::PlanResult& rs = result_b();
  sg::PlanParams scan_params = params;
  scan_params.classifier.flatness_ratio = hio::kSingleViewFlatnessRatio;
  REQUIRE(sg::ok(sg::plan(sp, g, scan_params, storage(), &rs)));
  MESSAGE("scan class " << std::string(sg::to_string(rs.object.cls)) << ", pool " << rs.pool_size << ", both fingers "
                        << rs.contacts.both_fingers << ", force closure " << rs.force_closure);
  REQUIRE(rs.num_best > 0);
  REQUIRE(rs.best[0].quality.force_closure);
  out.q_scan_on_scan = static_cast<double>(rs.best[0].quality.q);

  // The scan's best candidate, on the full mesh: contact search and quality
  // with the full object's centre of gravity and rho.
  sg::PlannerScratch& st = storage();
  REQUIRE(sg::ok(st.octree.build(fp, params.octree)));
  sg::GraspContacts c;
  REQUIRE(sg::ok(sg::find_contacts(st.octree, g, rs.best[0].candidate, params.slice, &c)));
  REQUIRE(c.outcome == sg::Outcome::kBothFingers);
  sg::GraspQuality q;
  REQUIRE(sg::ok(sg::evaluate_grasp(c, rf.cog, rf.rho, params.quality, st.hull, st.wrenches, &q)));
  out.force_closure = q.force_closure;
  out.q_scan_on_full = static_cast<double>(q.q);
  return out;
}


// A box: half sizes along its axes (rows, orthonormal, right-handed), centre.
struct Box {
  double half[3];
  double axes[3][3];
  double centre[3];
};

// The box's six faces as grids of about `step`, two triangles per cell.
std::string box_obj(const Box& b, double step) {
  std::string s, f;
  int nv = 0;
  for (int k = 0; k < 3; ++k) {
    for (const int side : {-1, 1}) {
      const int u = (k + 1) % 3, w = (k + 2) % 3;
      const int nu = static_cast<int>(std::round(2 * b.half[u] / step)), nw = static_cast<int>(std::round(2 * b.half[w] / step));
      const int base = nv + 1;
      for (int i = 0; i <= nu; ++i) {
        for (int j = 0; j <= nw; ++j) {
          double q[3];
          q[k] = side * b.half[k];
          q[u] = -b.half[u] + 2 * b.half[u] * i / nu;
          q[w] = -b.half[w] + 2 * b.half[w] * j / nw;
          s += "v";
          for (int c = 0; c < 3; ++c) {
            s += " " + std::to_string(b.centre[c] + q[0] * b.axes[0][c] + q[1] * b.axes[1][c] + q[2] * b.axes[2][c]);
          }
          s += "\n";
          ++nv;
        }
      }
      const auto id = [&](int i, int j) { return std::to_string(base + i * (nw + 1) + j); };
      for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nw; ++j) {
          if (side > 0) {
            f += "f " + id(i, j) + " " + id(i + 1, j) + " " + id(i + 1, j + 1) + "\nf " + id(i, j) + " " + id(i + 1, j + 1) + " " + id(i, j + 1) + "\n";
          } else {
            f += "f " + id(i, j) + " " + id(i + 1, j + 1) + " " + id(i + 1, j) + "\nf " + id(i, j) + " " + id(i, j + 1) + " " + id(i + 1, j + 1) + "\n";
          }
        }
      }
    }
  }
  return s + f;
}

// Prisms over convex polygons in the xy plane (metres, counter-clockwise),
// from z = 0 to h, in one mesh: sides as two triangles, caps as fans (an L is
// two of them side by side; the faces they share lie inside and no ray sees them).
std::string prisms_obj(const std::vector<std::vector<std::array<double, 2>>>& polygons, double h) {
  std::string v, f;
  int base = 1;
  for (const auto& poly : polygons) {
    const int m = static_cast<int>(poly.size());
    for (const double z : {0.0, h}) {
      for (const auto& p : poly) v += "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(z) + "\n";
    }
    const auto id = [&](int i, bool top) { return std::to_string(base + (i % m) + (top ? m : 0)); };
    for (int i = 0; i < m; ++i) {
      f += "f " + id(i, false) + " " + id(i + 1, false) + " " + id(i + 1, true) + "\nf " + id(i, false) + " " +
           id(i + 1, true) + " " + id(i, true) + "\n";
    }
    for (int i = 1; i + 1 < m; ++i) {
      f += "f " + id(0, false) + " " + id(i + 1, false) + " " + id(i, false) + "\nf " + id(0, true) + " " + id(i, true) +
           " " + id(i + 1, true) + "\n";
    }
    base += 2 * m;
  }
  return v + f;
}

// p in the box's frame (about its centre).
void box_local(const Box& b, const double* p, double q[3]) {
  for (int m = 0; m < 3; ++m) {
    q[m] = 0;
    for (int c = 0; c < 3; ++c) q[m] += (p[c] - b.centre[c]) * b.axes[m][c];
  }
}

// Distance from p to the box's surface (closed form).
double box_surface_distance(const Box& b, const double* p) {
  double q[3], out2 = 0, inside = -1e300;
  box_local(b, p, q);
  for (int m = 0; m < 3; ++m) {
    const double d = std::abs(q[m]) - b.half[m];
    if (d > 0) out2 += d * d;
    inside = std::max(inside, d);
  }
  return out2 > 0 ? std::sqrt(out2) : -inside;
}

// Face (k, side) of the box faces `eye` (its outward normal points toward it).
bool box_face_seen(const Box& b, int k, int side, const double* eye) {
  double dot = 0;
  for (int c = 0; c < 3; ++c) {
    const double centre = b.centre[c] + side * b.half[k] * b.axes[k][c];
    dot += side * b.axes[k][c] * (eye[c] - centre);
  }
  return dot > 0;
}

Box upright_box() {
  return Box{{0.03, 0.02, 0.05}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, 0.05}};
}

// The same box turned 30 degrees about z, then 20 about x, centred at (10, -20, 60) mm.
Box turned_box() {
  const double a = 30 * kPi / 180, c = 20 * kPi / 180;
  const double rz[3][3] = {{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}};
  const double rx[3][3] = {{1, 0, 0}, {0, std::cos(c), -std::sin(c)}, {0, std::sin(c), std::cos(c)}};
  Box b{{0.03, 0.02, 0.05}, {}, {0.01, -0.02, 0.06}};
  for (int m = 0; m < 3; ++m) {
    for (int i = 0; i < 3; ++i) {
      double v = 0;  // axis m = column m of rx * rz
      for (int j = 0; j < 3; ++j) v += rx[i][j] * rz[j][m];
      b.axes[m][i] = v;
    }
  }
  return b;
}

hio::LoadedPoints scan_with_normals(const std::string& mesh, const hio::ScanView& view) {
  const hio::LoadedPoints full = hio::load_object(mesh);
  const hio::ScanResult sc = hio::simulate_scan(full.triangles, view);
  hio::LoadedPoints scan;
  scan.xyz = sc.xyz;
  scan.count = sc.xyz.size() / 3;
  scan.point_cloud = true;
  scan.image_width = sc.width, scan.image_height = sc.height;  // as the organized PCD's loader sets them
  scan.image_border_points = sc.border_returns();
  hio::estimate_cloud_normals(scan, storage().octree, view.eye);
  return scan;
}

hio::ScanView view_from(const double eye[3], const double target[3]) {
  hio::ScanView v;
  for (int i = 0; i < 3; ++i) v.eye[i] = eye[i], v.target[i] = target[i];
  return v;
}
}  // namespace

TEST_SUITE("host.scan") {

TEST_CASE("a scan of a sphere: returns on the mesh, only the side facing the camera, seeded noise") {
  const std::string mesh = write_temp("sphere.obj", sphere_obj(0.04, 60, 120));
  const hio::LoadedPoints L = hio::load_object(mesh);
  hio::ScanView v;
  v.eye[0] = 0.25;
  v.eye[1] = 0.1;
  v.eye[2] = 0.12;
  v.width = 200;
  v.height = 150;
  v.noise_m = 0;
  const hio::ScanResult s = hio::simulate_scan(L.triangles, v);
  REQUIRE(s.rays() == 30000);
  const std::size_t n = s.xyz.size() / 3;
  // The sphere's centre is on the optical axis: its image is a disc of radius
  // f tan(asin(r / d)) pixels, f = (height / 2) / tan(fov / 2).
  const double d = std::sqrt(v.eye[0] * v.eye[0] + v.eye[1] * v.eye[1] + v.eye[2] * v.eye[2]);
  const double f = 75.0 / std::tan(22.5 * kPi / 180);
  const double disc = kPi * std::pow(f * std::tan(std::asin(0.04 / d)), 2);
  CHECK(static_cast<double>(n) == doctest::Approx(disc).epsilon(0.03));
  // The inscribed radius of the UV sphere's facets: r cos of half the largest angular step.
  const double r_in = 0.04 * std::cos(kPi / 61);
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = &s.xyz[3 * i];
    const double rr = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    REQUIRE(rr <= 0.04 + 1e-6);
    REQUIRE(rr >= r_in - 1e-6);
    REQUIRE(p[0] * v.eye[0] + p[1] * v.eye[1] + p[2] * v.eye[2] > 0);  // faces the camera
  }
  v.noise_m = 0.001;
  const hio::ScanResult a = hio::simulate_scan(L.triangles, v), b = hio::simulate_scan(L.triangles, v);
  CHECK(a.xyz == b.xyz);
  v.seed = 2;
  CHECK(hio::simulate_scan(L.triangles, v).xyz != a.xyz);
  fs::remove(mesh);
}

TEST_CASE("sphere and cylinder: the best scan grasp is force closure on the full mesh") {
  struct Case {
    std::string name;
    std::string obj;
    double eye[3];
    double target[3];
  };
  const Case cases[] = {
      {"sphere r 40 mm", sphere_obj(0.04, 60, 120), {0.30, 0.10, 0.15}, {0, 0, 0}},
      {"cylinder r 35 mm, 120 mm", cylinder_obj(0.035, 0.12, 0.0025, 0.0025, 96), {0.30, 0.12, 0.20}, {0, 0, 0.06}},
  };
  for (const Case& k : cases) {
    INFO(k.name);
    const std::string mesh = write_temp("object.obj", k.obj);
    hio::ScanView v;
    for (int i = 0; i < 3; ++i) {
      v.eye[i] = k.eye[i];
      v.target[i] = k.target[i];
    }
    const Compare c = scan_and_compare(mesh, v);
    MESSAGE(k.name << ": full mesh " << c.full_points << " points, best Q " << c.q_full_best << "; scan "
                   << c.scan_points << " points, best Q on the scan " << c.q_scan_on_scan
                   << ", the same grasp on the full mesh Q " << c.q_scan_on_full << " (ratio "
                   << c.q_scan_on_full / c.q_full_best << ")");
    CHECK(c.force_closure);
    CHECK(c.q_scan_on_full > 0);
    fs::remove(mesh);
  }
}

TEST_CASE("slicegrasp scan writes a PCD that plan reads with the camera as viewpoint") {
  const std::string mesh = write_temp("cli_sphere.obj", sphere_obj(0.04, 40, 80));
  const std::string pcd = write_temp("cli_scan.pcd", "");
  const slicegrasp_test::CliRun r = slicegrasp_test::run_cli(
      SLICEGRASP_CLI, {"scan", mesh, "--view", "0.3,0.1,0.15", "--resolution", "160x120", "--out", pcd});
  REQUIRE(r.code == 0);
  CHECK(r.out.find("returns of 19200 rays") != std::string::npos);
  const hio::LoadedPoints L = hio::load_object(pcd);
  CHECK(L.count > 500);
  CHECK(L.format == "PCD (binary)");
  const slicegrasp_test::CliRun p =
      slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.1,0.15"});
  CHECK(p.code == 0);
  CHECK(p.err.find("oriented toward the viewpoint (0.3, 0.1, 0.15)") != std::string::npos);
  const slicegrasp_test::CliRun bad =
      slicegrasp_test::run_cli(SLICEGRASP_CLI, {"scan", mesh, "--view", "0,0,0", "--out", pcd});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("the eye is at the target") != std::string::npos);
  fs::remove(mesh);
  fs::remove(pcd);
}

}  // TEST_SUITE

TEST_SUITE("host.scan.complete") {

TEST_CASE("a box seen from a corner: the box's frame, the added points on the hidden faces") {
  struct Case {
    std::string name;
    Box box;
    double eye[3];
  };
  const Case cases[] = {
      {"upright, from +x +y", upright_box(), {0.30, 0.20, 0.25}},
      {"upright, from -x +y", upright_box(), {-0.25, 0.30, 0.20}},
      {"upright, from +x -y", upright_box(), {0.20, -0.30, 0.30}},
      {"upright, from -x -y, low", upright_box(), {-0.30, -0.20, 0.15}},
      {"turned 30 deg about z, 20 about x", turned_box(), {0.30, 0.10, 0.30}},
  };
  for (const Case& k : cases) {
    INFO(k.name);
    const std::string mesh = write_temp("box.obj", box_obj(k.box, 0.0025));
    int seen = 0;
    for (int m = 0; m < 3; ++m) {
      for (const int side : {-1, 1}) seen += box_face_seen(k.box, m, side, k.eye) ? 1 : 0;
    }
    REQUIRE(seen == 3);  // a corner view
    hio::LoadedPoints scan = scan_with_normals(mesh, view_from(k.eye, k.box.centre));
    const std::size_t before = scan.count;
    const hio::BoxCompletion bc = hio::complete_box_scan(scan, k.eye);
    MESSAGE(k.name << ": " << bc.reason << "; " << bc.surface_fraction * 100 << "% of the points on its faces; corner ratio "
                   << bc.corner_ratio);
    CHECK(bc.corner_ratio >= 0.4);
    REQUIRE(bc.completed);
    CHECK(bc.faces_added == 3);
    CHECK(scan.count == before + bc.added);
    CHECK(scan.normals.size() == 3 * scan.count);
    // The frame: each axis within 2 degrees of one of the box's.
    for (int m = 0; m < 3; ++m) {
      double best = 0;
      for (int t = 0; t < 3; ++t) {
        double d = 0;
        for (int c = 0; c < 3; ++c) d += bc.axes[m][c] * k.box.axes[t][c];
        best = std::max(best, std::abs(d));
      }
      CHECK(best >= std::cos(2 * kPi / 180));
    }
    // Every added point near the true surface (the scan has 0.5 mm range
    // noise), on a hidden face, its normal outward there.
    std::vector<double> dist;
    std::size_t on_hidden = 0, outward = 0;
    for (std::size_t i = before; i < scan.count; ++i) {
      const double* p = &scan.xyz[3 * i];
      dist.push_back(box_surface_distance(k.box, p));
      double q[3];
      box_local(k.box, p, q);
      int f = 0;  // the face it lies nearest
      for (int m = 1; m < 3; ++m) {
        if (k.box.half[m] - std::abs(q[m]) < k.box.half[f] - std::abs(q[f])) f = m;
      }
      const int side = q[f] > 0 ? 1 : -1;
      // On a hidden face: within 1 mm of its plane and inside its outline (a
      // point on an edge is as near a seen face).
      bool hidden = false;
      for (int m = 0; m < 3; ++m) {
        for (const int sd : {-1, 1}) {
          if (box_face_seen(k.box, m, sd, k.eye) || std::abs(q[m] - sd * k.box.half[m]) > 0.001) continue;
          bool inside = true;
          for (int o = 0; o < 3; ++o) inside = inside && (o == m || std::abs(q[o]) <= k.box.half[o] + 0.001);
          hidden = hidden || inside;
        }
      }
      on_hidden += hidden ? 1u : 0u;
      double nd = 0;
      for (int c = 0; c < 3; ++c) nd += scan.normals[3 * i + static_cast<std::size_t>(c)] * side * k.box.axes[f][c];
      outward += nd > std::cos(30 * kPi / 180) ? 1u : 0u;
    }
    std::sort(dist.begin(), dist.end());
    const double p95 = dist[dist.size() * 95 / 100], worst = dist.back();
    MESSAGE(k.name << ": distance of the added points to the box surface: 95% within " << p95 * 1000
                   << " mm, all within " << worst * 1000 << " mm");
    CHECK(p95 <= 0.001);
    CHECK(worst <= 0.0015);
    CHECK(on_hidden == bc.added);
    CHECK(static_cast<double>(outward) >= 0.9 * static_cast<double>(bc.added));
    // The hidden faces are covered: a 5 mm grid on each (3 mm in from its
    // edges) has an added point within 4 mm of nearly every node.
    std::size_t nodes = 0, covered = 0;
    for (int m = 0; m < 3; ++m) {
      for (const int side : {-1, 1}) {
        if (box_face_seen(k.box, m, side, k.eye)) continue;
        const int u = (m + 1) % 3, w = (m + 2) % 3;
        for (double a = -k.box.half[u] + 0.003; a <= k.box.half[u] - 0.003; a += 0.005) {
          for (double b = -k.box.half[w] + 0.003; b <= k.box.half[w] - 0.003; b += 0.005) {
            double q[3];
            q[m] = side * k.box.half[m], q[u] = a, q[w] = b;
            double node[3];
            for (int c = 0; c < 3; ++c) {
              node[c] = k.box.centre[c] + q[0] * k.box.axes[0][c] + q[1] * k.box.axes[1][c] + q[2] * k.box.axes[2][c];
            }
            ++nodes;
            for (std::size_t i = before; i < scan.count; ++i) {
              const double* p = &scan.xyz[3 * i];
              const double dx = p[0] - node[0], dy = p[1] - node[1], dz = p[2] - node[2];
              if (dx * dx + dy * dy + dz * dz <= 0.004 * 0.004) {
                ++covered;
                break;
              }
            }
          }
        }
      }
    }
    MESSAGE(k.name << ": " << covered << " of " << nodes << " grid nodes on the hidden faces covered");
    CHECK(static_cast<double>(covered) >= 0.95 * static_cast<double>(nodes));
    fs::remove(mesh);
  }
}

TEST_CASE("the completed box scan: most of its best grasps are force closure on the full mesh") {
  for (const Box& box : {upright_box(), turned_box()}) {
    const double eye[3] = {0.30, 0.20, 0.25};
    const std::string mesh = write_temp("box_plan.obj", box_obj(box, 0.0025));
    const hio::LoadedPoints full = hio::load_object(mesh);
    const sg::GripperModel g = sg::default_gripper();
    const sg::PlanParams params;
    const sg::PointSet fp{full.xyz.data(), nullptr, full.count, 3};
    const sg::PlanResult& rf = plan_full_mesh(full);

    hio::LoadedPoints scan = scan_with_normals(mesh, view_from(eye, box.centre));
    sg::PlanParams scan_params = params;
    scan_params.classifier.flatness_ratio = hio::kSingleViewFlatnessRatio;
    sg::PlanResult& rs = result_b();
    {
      const sg::PointSet sp{scan.xyz.data(), scan.normals.data(), scan.count, 3};
      REQUIRE(sg::ok(sg::plan(sp, g, scan_params, storage(), &rs)));
      MESSAGE("as seen: " << scan.count << " points, both fingers " << rs.contacts.both_fingers
                          << ", force closure " << rs.force_closure);
    }
    const hio::BoxCompletion bc = hio::complete_box_scan(scan, eye);
    MESSAGE(bc.reason);
    REQUIRE(bc.completed);
    const sg::PointSet sp{scan.xyz.data(), scan.normals.data(), scan.count, 3};
    REQUIRE(sg::ok(sg::plan(sp, g, scan_params, storage(), &rs)));
    MESSAGE("completed: " << scan.count << " points, both fingers " << rs.contacts.both_fingers
                          << ", force closure " << rs.force_closure);
    REQUIRE(rs.num_best > 0);
    REQUIRE(rs.best[0].quality.force_closure);
    // The completed scan's best grasps, on the full mesh: contact search and
    // quality with the full object's centre of gravity and rho. Most are
    // force closure there; contacts near an edge of the box can lose it (the
    // mesh's normals there are estimated across two faces).
    sg::PlannerScratch& st = storage();
    REQUIRE(sg::ok(st.octree.build(fp, params.octree)));
    std::size_t fc = 0;
    double best_q = 0;
    for (std::size_t b = 0; b < rs.num_best; ++b) {
      sg::GraspContacts c;
      REQUIRE(sg::ok(sg::find_contacts(st.octree, g, rs.best[b].candidate, params.slice, &c)));
      CHECK(c.outcome == sg::Outcome::kBothFingers);
      sg::GraspQuality q;
      REQUIRE(sg::ok(sg::evaluate_grasp(c, rf.cog, rf.rho, params.quality, st.hull, st.wrenches, &q)));
      MESSAGE("  rank " << b + 1 << ": Q " << rs.best[b].quality.q << " on the completed scan, " << q.q
                        << std::string(q.force_closure ? " (force closure)" : " (not force closure)") << " on the full mesh");
      if (q.force_closure) ++fc, best_q = std::max(best_q, static_cast<double>(q.q));
    }
    const double full_best = static_cast<double>(rf.best[0].quality.q);
    MESSAGE(fc << " of the best " << rs.num_best << " force closure on the full mesh; the best of them Q " << best_q
               << ", the full mesh's best " << full_best << " (ratio " << best_q / full_best << ")");
    CHECK(2 * fc > rs.num_best);
    CHECK(best_q >= 0.6 * full_best);
    fs::remove(mesh);
  }
}

TEST_CASE("not completed: a sphere, cylinders, a wedge, an L, a box face-on, a plate edge-on, not one view, no normals") {
  // Scans `obj` from eye toward target, completes, and checks that nothing was added.
  const auto left_as_seen = [](const char* name, const std::string& obj, const double eye[3], const double target[3],
                               const double up[3]) {
    const std::string mesh = write_temp(std::string("c_") + name + ".obj", obj);
    hio::ScanView v = view_from(eye, target);
    for (int i = 0; i < 3; ++i) v.up[i] = up[i];
    hio::LoadedPoints scan = scan_with_normals(mesh, v);
    const std::size_t n = scan.count;
    const hio::BoxCompletion bc = hio::complete_box_scan(scan, eye);
    MESSAGE(std::string(name) << ": " << bc.reason);
    CHECK_FALSE(bc.completed);
    CHECK(scan.count == n);
    CHECK(bc.added == 0);
    fs::remove(mesh);
    return bc;
  };
  const double z_up[3] = {0, 0, 1}, x_up[3] = {1, 0, 0};
  const double origin[3] = {0, 0, 0}, eye_s[3] = {0.30, 0.10, 0.15};
  hio::BoxCompletion bc = left_as_seen("sphere", sphere_obj(0.04, 60, 120), eye_s, origin, z_up);
  CHECK_FALSE(bc.box_like);
  CHECK(bc.reason.find("not a box") != std::string::npos);

  const double eye_c[3] = {0.30, 0.12, 0.20}, target_c[3] = {0, 0, 0.06};
  bc = left_as_seen("cylinder", cylinder_obj(0.035, 0.12, 0.0025, 0.0025, 96), eye_c, target_c, z_up);
  CHECK_FALSE(bc.box_like);

  // From above, a cylinder's cap dominates and its side is seen at a grazing
  // angle: 87% of the normals on three axes, 100% of the points on the faces
  // of a box, which once made a 120 x 68 x 67 mm box of it, corners 12 mm
  // outside the cylinder. Its cap's corners are empty.
  const double eye_top_c[3] = {0.05, 0.05, 0.5}, eye_puck[3] = {0.1, 0.05, 0.3};
  bc = left_as_seen("cylinder_from_above", cylinder_obj(0.035, 0.12, 0.0025, 0.0025, 96), eye_top_c, origin, z_up);
  CHECK_MESSAGE(bc.reason.find("not a box (a corner of the face") != std::string::npos, bc.reason);
  bc = left_as_seen("puck", cylinder_obj(0.04, 0.02, 0.0025, 0.0025, 96), eye_puck, origin, z_up);
  CHECK_MESSAGE(bc.reason.find("not a box (a corner of the face") != std::string::npos, bc.reason);

  // A wedge (a right triangle of legs 100 and 60 mm, 50 mm tall) and an L
  // (100 x 60 mm, a 60 x 30 mm notch, 40 mm tall), in views where all the
  // other tests pass (normals on three axes, points on a bounding box's
  // faces): a triangle's or an L's face leaves a corner of its rectangle empty.
  const double eye_w[3] = {0.4713, 0.0300, -0.3535}, eye_l[3] = {-0.2156, -0.4301, 0.1424}, target_wl[3] = {0.05, 0.03, 0};
  bc = left_as_seen("wedge", prisms_obj({{{0, 0}, {0.1, 0}, {0, 0.06}}}, 0.05), eye_w, target_wl, z_up);
  CHECK_MESSAGE(bc.reason.find("not a box (a corner of the face") != std::string::npos, bc.reason);
  bc = left_as_seen("L", prisms_obj({{{0, 0}, {0.1, 0}, {0.1, 0.03}, {0, 0.03}}, {{0, 0.03}, {0.04, 0.03}, {0.04, 0.06}, {0, 0.06}}}, 0.04),
                    eye_l, target_wl, z_up);
  CHECK_MESSAGE(bc.reason.find("not a box (a corner of the face") != std::string::npos, bc.reason);

  // Straight down onto the top: one face, no depth seen.
  const Box box = upright_box();
  const double eye_top[3] = {0, 0, 0.4};
  bc = left_as_seen("box_face_on", box_obj(box, 0.0025), eye_top, box.centre, x_up);
  CHECK(bc.box_like);
  CHECK(bc.reason.find("no seen face shows the depth behind the face opposite -axis 1") != std::string::npos);

  // A 150 x 70 x 8 mm plate on the table, seen from 2 cm above its plane: its
  // top, at 92 degrees' incidence, shows 44 of its 70 mm, which once made a
  // 44 mm-deep box of it. A face seen so obliquely fixes no extent.
  const Box plate{{0.035, 0.075, 0.004}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, 0.004}};
  const double eye_low[3] = {0.4, 0, 0.02}, target_low[3] = {0, 0, 0.02};
  left_as_seen("plate_edge_on", box_obj(plate, 0.0025), eye_low, target_low, z_up);

  // A cloud of the whole object (data/phone.ply: a 145 x 70 x 8 mm phone,
  // every side sampled) is not one view: the faces behind it hold points.
  {
    hio::LoadedPoints phone = hio::load_object(std::string(SLICEGRASP_SOURCE_DIR) + "/data/phone.ply");
    REQUIRE(phone.point_cloud);
    const double eye_p[3] = {0.3, 0.1, 0.15};
    hio::estimate_cloud_normals(phone, storage().octree, eye_p);
    const std::size_t n = phone.count;
    bc = hio::complete_box_scan(phone, eye_p);
    MESSAGE("phone.ply: " << bc.reason);
    CHECK_FALSE(bc.completed);
    CHECK(phone.count == n);
  }
  // One view plus points on a face behind the box (as a second sensor's would
  // be): the cloud is not one view, and nothing is added.
  {
    const double eye_m[3] = {0.30, 0.20, 0.25};
    const std::string mm = write_temp("c_merged.obj", box_obj(box, 0.0025));
    hio::LoadedPoints merged = scan_with_normals(mm, view_from(eye_m, box.centre));
    for (double y = -0.015; y <= 0.015; y += 0.003) {
      for (double z = 0.01; z <= 0.09; z += 0.003) {
        merged.xyz.insert(merged.xyz.end(), {-0.03, y, z});  // the face x = -30 mm, hidden from eye_m
        merged.normals.insert(merged.normals.end(), {1, 0, 0});
        ++merged.count;
      }
    }
    const std::size_t n = merged.count;
    bc = hio::complete_box_scan(merged, eye_m);
    MESSAGE("one view and a hidden face's points: " << bc.reason);
    CHECK_FALSE(bc.completed);
    CHECK(merged.count == n);
    CHECK(bc.reason.find("hold points: the cloud is not one view") != std::string::npos);
    fs::remove(mm);
  }

  const std::string bm = write_temp("c_box.obj", box_obj(box, 0.0025));
  hio::ScanView top = view_from(eye_top, box.centre);
  top.up[0] = 1, top.up[2] = 0;
  hio::LoadedPoints b = scan_with_normals(bm, top);
  b.normals.clear();
  CHECK_THROWS_WITH_AS(hio::complete_box_scan(b, eye_top), doctest::Contains("needs one normal per point"),
                       std::invalid_argument);
  // A viewpoint beyond the core's extent bound (1,000 km from the first
  // point) is a LoadError that names the file and the viewpoint; the same
  // cloud moved 5,200 km (a UTM northing) completes as it does at home.
  const double eye_c3[3] = {0.3, 0.2, 0.25};
  hio::LoadedPoints seen = scan_with_normals(bm, view_from(eye_c3, box.centre)), far = seen;
  const double eye_far[3] = {-3e6, 0, 0};
  CHECK_THROWS_WITH_AS(hio::complete_box_scan(seen, eye_far),
                       doctest::Contains(": box completion: the viewpoint (-3e+06, 0, 0) lies 3000.0 km from the cloud's first point"),
                       hio::LoadError);
  for (std::size_t i = 0; i < far.count; ++i) far.xyz[3 * i + 1] += 5.2e6;
  const double eye_c3_far[3] = {eye_c3[0], eye_c3[1] + 5.2e6, eye_c3[2]};
  const hio::BoxCompletion at_home = hio::complete_box_scan(seen, eye_c3), moved = hio::complete_box_scan(far, eye_c3_far);
  MESSAGE("at home: " << at_home.reason << "; moved 5,200 km: " << moved.reason);
  CHECK(at_home.completed);
  CHECK(moved.completed);
  CHECK(moved.added == at_home.added);
  CHECK(moved.reason == at_home.reason);
  fs::remove(bm);
}

TEST_CASE("slicegrasp plan --viewpoint completes a box scan; --complete off plans it as seen") {
  const Box box = upright_box();
  const std::string mesh = write_temp("cli_box.obj", box_obj(box, 0.0025));
  const std::string pcd = write_temp("cli_box.pcd", "");
  REQUIRE(slicegrasp_test::run_cli(SLICEGRASP_CLI, {"scan", mesh, "--view", "0.3,0.2,0.25", "--target", "0,0,0.05",
                                                    "--out", pcd})
              .code == 0);
  const slicegrasp_test::CliRun on = slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.2,0.25"});
  CHECK(on.code == 0);
  CHECK_MESSAGE(on.err.find("box completion: a 59") != std::string::npos, on.err);
  CHECK(on.err.find("box seen from one side: its 3 hidden faces added") != std::string::npos);
  CHECK(on.out.find("found 0\n") == std::string::npos);
  const slicegrasp_test::CliRun off =
      slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.2,0.25", "--complete", "off"});
  CHECK(off.code == 0);
  CHECK(off.err.find("box completion") == std::string::npos);
  // The JSON says what was added; the added points are planned on.
  const slicegrasp_test::CliRun js =
      slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.2,0.25", "--json", "-"});
  REQUIRE(js.code == 0);
  const std::size_t seen = hio::load_object(pcd).count;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  const nlohmann::json& c = j.at("completion");
  CHECK(c.at("box_like") == true);
  CHECK(c.at("completed") == true);
  CHECK(c.at("faces_added") == 3);
  CHECK(j.at("object").at("points").get<std::size_t>() == seen + c.at("points_added").get<std::size_t>());
  CHECK(c.at("reason").get<std::string>().find("its 3 hidden faces added") != std::string::npos);
  for (int a = 0; a < 3; ++a) {
    CHECK(c.at("hi")[static_cast<std::size_t>(a)].get<double>() > c.at("lo")[static_cast<std::size_t>(a)].get<double>());
  }
  const slicegrasp_test::CliRun js_off = slicegrasp_test::run_cli(
      SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.2,0.25", "--complete", "off", "--json", "-"});
  REQUIRE(js_off.code == 0);
  const nlohmann::json j_off = nlohmann::json::parse(js_off.out);
  CHECK(j_off.at("completion").is_null());
  CHECK(j_off.at("object").at("points").get<std::size_t>() == seen);
  const slicegrasp_test::CliRun bad =
      slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", "0.3,0.2,0.25", "--complete", "mirror"});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("--complete") != std::string::npos);
  fs::remove(mesh);
  fs::remove(pcd);
}

TEST_CASE("a bar cut by the image border is left as seen; in full view it is completed to its length") {
  // A 200 x 30 x 20 mm bar on the table, seen from 15 cm in front of it: the
  // image (320 x 240, 45 degrees) holds 171 of its 200 mm, which once made a
  // 171 mm box of it, its end face where the image ends. From 20 cm the
  // whole bar is in view.
  const Box bar{{0.1, 0.015, 0.01}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, 0.01}};
  const std::string mesh = write_temp("cli_bar.obj", box_obj(bar, 0.0025));
  const std::string pcd = write_temp("cli_bar.pcd", "");
  const auto plan_view = [&](const char* eye) {
    REQUIRE(slicegrasp_test::run_cli(SLICEGRASP_CLI, {"scan", mesh, "--view", eye, "--target", "0,0,0.01", "--out", pcd})
                .code == 0);
    const slicegrasp_test::CliRun r = slicegrasp_test::run_cli(SLICEGRASP_CLI, {"plan", pcd, "--viewpoint", eye, "--json", "-"});
    REQUIRE(r.code == 0);
    return nlohmann::json::parse(r.out).at("completion");
  };
  // The organized PCD keeps the image: the loader counts the returns on its
  // border, as the scan itself does.
  {
    hio::ScanView v;
    const double eye[3] = {0, -0.15, 0.05}, target[3] = {0, 0, 0.01};
    for (int i = 0; i < 3; ++i) v.eye[i] = eye[i], v.target[i] = target[i];
    const hio::LoadedPoints full = hio::load_object(mesh);
    const hio::ScanResult sc = hio::simulate_scan(full.triangles, v);
    REQUIRE(sc.border_returns() > 0);
    hio::write_pcd(pcd, sc, eye);
    const hio::LoadedPoints back = hio::load_object(pcd);
    CHECK(back.image_width == 320);
    CHECK(back.image_height == 240);
    CHECK(back.image_border_points == sc.border_returns());
    CHECK(back.count <= sc.pixels.size());
    CHECK(back.count + 10 >= sc.pixels.size());  // float rounding may merge a few returns
    std::size_t brute = 0;  // every return whose pixel is on row 0 or 239, or column 0 or 319
    for (const std::size_t p : sc.pixels) brute += (p / 320 == 0 || p / 320 == 239 || p % 320 == 0 || p % 320 == 319);
    CHECK(brute == sc.border_returns());
  }
  const nlohmann::json cut = plan_view("0,-0.15,0.05");
  MESSAGE(cut.at("reason").get<std::string>());
  CHECK(cut.at("box_like") == true);
  CHECK(cut.at("completed") == false);
  CHECK(cut.at("reason").get<std::string>().find("of the sensor's returns lie on the border of its 320 x 240 image") !=
        std::string::npos);
  const nlohmann::json whole = plan_view("0,-0.2,0.05");
  MESSAGE(whole.at("reason").get<std::string>());
  REQUIRE(whole.at("completed") == true);
  double longest = 0;
  for (std::size_t a = 0; a < 3; ++a) longest = std::max(longest, whole.at("hi")[a].get<double>() - whole.at("lo")[a].get<double>());
  CHECK(longest == doctest::Approx(0.2).epsilon(0.02));
  fs::remove(mesh);
  fs::remove(pcd);
}

}  // TEST_SUITE
