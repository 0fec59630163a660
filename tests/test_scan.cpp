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
//   * the command line: `slicegrasp scan` writes a PCD that `plan` reads.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// Plans the full mesh and its scan, then evaluates the best scan grasp on the full mesh.
Compare scan_and_compare(const std::string& mesh, const hio::ScanView& view) {
  Compare out;
  const hio::LoadedPoints full = hio::load_object(mesh);
  REQUIRE(!full.triangles.empty());
  out.full_points = full.count;
  const sg::GripperModel g = sg::default_gripper();
  sg::PlanParams params;
  const sg::PointSet fp{full.xyz.data(), nullptr, full.count, 3};
  sg::PlanResult& rf = result_a();
  REQUIRE(sg::ok(sg::plan(fp, g, params, storage(), &rf)));
  REQUIRE(rf.num_best > 0);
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
  REQUIRE(s.rays == 30000);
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
