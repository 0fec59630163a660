// test_cli.cpp — the `slicegrasp` executable, run as a user would run it.
//
//  * `plan data/bottle.obj --json -`: exit 0, JSON on stdout (schema
//    slicegrasp.plan/1), summary on stderr; the grasps are ranked (found
//    first, q descending); and every grasp's quality is recomputed here from
//    the JSON alone (its contacts and the `evaluation` block) with the core's
//    contact_wrenches() and the full quickhull Hull6::compute() — not the
//    support-point HullBase::epsilon() the command line uses for the default
//    epsilon metric — and must agree to 1e-9 relative.
//  * the volume metric and the soft-finger model, recomputed the same way;
//  * usage errors exit 2 with a message naming the option; a missing input
//    exits 2 naming the file.
//
// SLICEGRASP_CLI (compile definition) is the executable ($<TARGET_FILE:slicegrasp>),
// SLICEGRASP_SOURCE_DIR the repository.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#if defined(SLICEGRASP_HAVE_PLANJSON)
#include "slicegrasp/gripper/plan_json.hpp"
#endif

#include "slicegrasp/hull6.hpp"
#include "support/cli_run.hpp"
#include "support/obj_text.hpp"
#include "slicegrasp/quality.hpp"
#include "slicegrasp/wrench.hpp"

namespace fs = std::filesystem;
namespace sg = slicegrasp;
using Json = nlohmann::json;

namespace {

const std::string kCli = SLICEGRASP_CLI;
const std::string kBottle = std::string(SLICEGRASP_SOURCE_DIR) + "/data/bottle.obj";
const std::string kApple = std::string(SLICEGRASP_SOURCE_DIR) + "/data/apple.ply";
const std::string kBox = std::string(SLICEGRASP_SOURCE_DIR) + "/data/box.obj";

using slicegrasp_test::slurp;
using Run = slicegrasp_test::CliRun;

// Runs the executable with `args` (each quoted), stdin from /dev/null.
Run run(std::initializer_list<std::string> args) {
  return slicegrasp_test::run_cli(kCli, std::vector<std::string>(args));
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

sg::Vec3 vec3(const Json& j) {
  REQUIRE(j.is_array());
  REQUIRE(j.size() == 3);
  return sg::Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

double rel(double a, double b) {
  const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
  return std::abs(a - b) / scale;
}

// The recomputation's hull: the planner's largest grasp, full quickhull pools.
sg::Hull6<sg::kMaxWrenchesPerGrasp, 65536>& hull() {
  static sg::Hull6<sg::kMaxWrenchesPerGrasp, 65536> h;
  return h;
}

struct Recomputed {
  sg::HullResult hull;
  sg::Vec3 centre = sg::Vec3::Zero();
  double d = 0;
  double q = 0;
};

// Quality of one JSON grasp from its contacts and the evaluation block only.
Recomputed recompute(const Json& grasp, const Json& ev) {
  sg::FrictionParams fr;
  fr.mu = ev.at("mu").get<double>();
  fr.cone_edges = ev.at("cone_edges").get<std::uint32_t>();
  const std::string model = ev.at("contact_model").get<std::string>();
  REQUIRE((model == "point" || model == "soft"));
  fr.model = model == "soft" ? sg::ContactModel::kSoftFinger : sg::ContactModel::kPointWithFriction;
  fr.torsion_radius = ev.at("torsion_radius_m").get<double>();
  REQUIRE(ev.at("wrenches_per_contact").get<std::size_t>() == sg::wrenches_per_contact(fr));
  const sg::Vec3 cog = vec3(ev.at("centre_of_gravity"));
  const double rho = ev.at("rho_m").get<double>();
  sg::HullParams hp;
  hp.distance_tolerance = ev.at("distance_tolerance").get<double>();
  hp.closure_tolerance = ev.at("closure_tolerance").get<double>();

  const Json& contacts = grasp.at("contacts");
  REQUIRE(contacts.is_array());
  REQUIRE(!contacts.empty());
  const std::size_t per = sg::wrenches_per_contact(fr);
  std::vector<sg::Wrench> w(contacts.size() * per);
  Recomputed r;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Json& c = contacts[i];
    const sg::Vec3 p = vec3(c.at("position"));
    const sg::Vec3 n = vec3(c.at("normal"));
    CHECK(std::abs(n.norm() - 1.0) < 1e-9);
    REQUIRE(sg::contact_wrenches(p, n, cog, rho, fr, sg::Span<sg::Wrench>(&w[i * per], per)) ==
            sg::Status::kOk);
    // cone_u as JSON_SCHEMA.md documents it: Eigen's unitOrthogonal of n_in,
    // and edge 0 of the cone is (n_in + mu u) / sqrt(1 + mu^2).
    const sg::Vec3 n_in = -n.normalized();
    const sg::Vec3 u = vec3(c.at("cone_u"));
    CHECK((u - n_in.unitOrthogonal()).norm() < 1e-9);
    const sg::Vec3 f0 = (n_in + fr.mu * u) / std::sqrt(1.0 + fr.mu * fr.mu);
    CHECK((f0 - w[i * per].head<3>()).norm() < 1e-9);
    r.centre += p;
  }
  r.centre /= static_cast<double>(contacts.size());
  r.d = (r.centre - cog).norm() / rho;
  REQUIRE(hull().compute(sg::Span<const sg::Wrench>(w.data(), w.size()), hp, &r.hull) ==
          sg::Status::kOk);
  const std::string metric = ev.at("metric").get<std::string>();
  const double vref = ev.at("volume_reference").get<double>();
  const double x = metric == "volume" ? (r.hull.force_closure ? r.hull.volume / vref : 0.0)
                                      : r.hull.epsilon;
  r.q = 1.0 / (1.0 + r.d) + x;
  return r;
}

// Parses a successful `--json -` run and checks the schema's shape.
Json parse_plan(const Run& r) {
  INFO("stderr: " << r.err);
  REQUIRE(r.code == 0);
  Json j;
  REQUIRE_NOTHROW(j = Json::parse(r.out));
  CHECK(j.at("schema") == "slicegrasp.plan/1");
  for (const char* k : {"schema", "version", "file", "scale", "object", "completion", "gripper",
                        "evaluation", "pool", "summary", "timing_s", "grasps"}) {
    CHECK_MESSAGE(j.contains(k), k);
  }
  for (const char* k : {"points", "class", "centroid", "axes", "eigenvalues", "extent_lo",
                        "extent_hi", "rho"}) {
    CHECK_MESSAGE(j.at("object").contains(k), k);
  }
  for (const char* k : {"mu", "cone_edges", "contact_model", "torsion_radius_m", "rho_m",
                        "centre_of_gravity", "epsilon_threshold", "metric", "volume_reference",
                        "distance_tolerance", "closure_tolerance"}) {
    CHECK_MESSAGE(j.at("evaluation").contains(k), k);
  }
  for (const char* k : {"tested", "evaluated", "force_closure", "found", "hull_capacity_errors",
                        "both_fingers", "one_finger", "no_finger_contact", "empty_slice",
                        "start_collision", "fingers_collide"}) {
    CHECK_MESSAGE(j.at("summary").contains(k), k);
  }
  const Json& g = j.at("gripper");
  for (const char* k : {"palm_width_m", "palm_depth_m", "palm_thickness_m", "finger_spacing_m",
                        "finger", "tendon"}) {
    CHECK_MESSAGE(g.contains(k), k);
  }
  CHECK(g.at("finger").size() == 11);  // every FingerModel field
  CHECK(g.at("tendon").size() == 7);   // every TendonModel field
  return j;
}

// Ranking, counts and every grasp's recomputed quality.
void check_plan(const Json& j, std::size_t best_k) {
  const Json& s = j.at("summary");
  const Json& grasps = j.at("grasps");
  const Json& ev = j.at("evaluation");
  const std::size_t tested = s.at("tested").get<std::size_t>();
  const std::size_t evaluated = s.at("evaluated").get<std::size_t>();
  const std::size_t found = s.at("found").get<std::size_t>();
  CHECK(tested == j.at("pool").at("size").get<std::size_t>());
  CHECK(evaluated + s.at("hull_capacity_errors").get<std::size_t>() ==
        s.at("both_fingers").get<std::size_t>());
  CHECK(s.at("force_closure").get<std::size_t>() <= evaluated);
  CHECK(found <= s.at("force_closure").get<std::size_t>());
  CHECK(s.at("both_fingers").get<std::size_t>() + s.at("one_finger").get<std::size_t>() +
            s.at("no_finger_contact").get<std::size_t>() + s.at("empty_slice").get<std::size_t>() +
            s.at("start_collision").get<std::size_t>() + s.at("fingers_collide").get<std::size_t>() ==
        tested);
  REQUIRE(grasps.is_array());
  CHECK(grasps.size() == std::min(best_k, evaluated));
  REQUIRE(!grasps.empty());
  const double thr = ev.at("epsilon_threshold").get<double>();
  const bool volume = ev.at("metric") == "volume";
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    const Json& g = grasps[k];
    INFO("grasp rank " << k + 1 << " (pool index " << g.at("index") << ")");
    CHECK(g.at("rank").get<std::size_t>() == k + 1);
    if (k > 0) {
      const Json& prev = grasps[k - 1];
      // Found grasps first; among equals, q descending.
      CHECK((prev.at("found").get<bool>() || !g.at("found").get<bool>()));
      if (prev.at("found") == g.at("found")) {
        CHECK(prev.at("q").get<double>() >= g.at("q").get<double>());
      }
    }
    const Recomputed r = recompute(g, ev);
    const double eps = g.at("epsilon").get<double>();
    CHECK(r.hull.force_closure == g.at("force_closure").get<bool>());
    CHECK(r.hull.rank == g.at("wrench_rank").get<int>());
    // A hull recovered by a joggle (see hull6.hpp) is exact to about the move.
    const double jog = g.at("hull_joggle").get<double>() + r.hull.joggle;
    const double tol = jog > 0 ? 1e-9 + 100 * jog : 1e-9;
    CHECK_MESSAGE(rel(r.hull.epsilon, eps) <= tol,
                  "epsilon: JSON " << eps << ", recomputed " << r.hull.epsilon);
    CHECK(rel(r.d, g.at("d").get<double>()) <= 1e-9);
    CHECK((r.centre - vec3(g.at("grasp_centre"))).norm() <= 1e-12);
    CHECK(g.at("found").get<bool>() == (r.hull.force_closure && r.hull.epsilon >= thr));
    CHECK_MESSAGE(rel(r.q, g.at("q").get<double>()) <= tol,
                  "q: JSON " << g.at("q") << ", recomputed " << r.q);
    if (volume) {
      REQUIRE(g.at("volume").is_number());
      CHECK(rel(r.hull.volume, g.at("volume").get<double>()) <= tol);
    } else {
      CHECK(g.at("volume").is_null());
    }
    // Shape of the rest of the grasp.
    CHECK(g.at("pose").at("R").size() == 9);
    CHECK(g.at("joints_rad").size() == 2);
    CHECK(g.at("stops").size() == 2);
    for (const Json& c : g.at("contacts")) {
      for (const char* key : {"link", "point", "position", "normal", "along_m"}) {
        CHECK_MESSAGE(c.contains(key), key);
      }
    }
  }
  // Every grasp found when any were found beyond K; found ones lead.
  if (found >= grasps.size()) {
    for (const Json& g : grasps) CHECK(g.at("found").get<bool>());
  }
}

}  // namespace

TEST_SUITE("host.cli") {

TEST_CASE("plan bottle.obj --json -: schema, ranking, epsilon recomputed from the file") {
  const Run r = run({"plan", kBottle, "--json", "-"});
  const Json j = parse_plan(r);
  CHECK(j.at("file") == kBottle);
  CHECK(j.at("object").at("points") == 9746);
  CHECK(j.at("object").at("class") == "1-D");
  CHECK(j.at("evaluation").at("metric") == "epsilon");
  CHECK(j.at("evaluation").at("mu") == 0.5);
  CHECK(j.at("evaluation").at("cone_edges") == 8);
  CHECK(j.at("evaluation").at("contact_model") == "point");
  CHECK(j.at("evaluation").at("epsilon_threshold") == 0.01);
  CHECK(j.at("summary").at("found").get<std::size_t>() > 0);
  check_plan(j, 5);
  // The human summary went to stderr.
  CHECK(contains(r.err, "tested"));
  CHECK(contains(r.err, "per tested grasp"));
  CHECK(contains(r.err, "fingers collide"));
}

TEST_CASE("plan bottle.obj: every best grasp refined on the mesh, its tendon command recomputed") {
  const Run r = run({"plan", kBottle, "--json", "-", "--best", "3"});
  const Json j = parse_plan(r);
  const Json& f = j.at("gripper").at("finger");
  const Json& t = j.at("gripper").at("tendon");
  const double r1 = t.at("proximal_pulley_radius_m"), r2 = t.at("distal_pulley_radius_m");
  const double spool = t.at("spool_radius_m");
  const double open[2] = {f.at("open_proximal_rad"), f.at("open_distal_rad")};
  const double lo[2] = {f.at("proximal_limits_rad")[0], f.at("distal_limits_rad")[0]};
  const double hi[2] = {f.at("proximal_limits_rad")[1], f.at("distal_limits_rad")[1]};
  const double pi = 3.14159265358979323846;
  REQUIRE(j.at("grasps").size() == 3);
  for (const Json& g : j.at("grasps")) {
    const Json& rf = g.at("refined");
    REQUIRE(rf.is_object());
    CHECK(rf.at("outcome") == "both fingers");
    CHECK(rf.at("start") != "rejected");
    CHECK(rf.at("contacts").size() >= 2);
    const Json& q = rf.at("quality");
    REQUIRE(q.is_object());
    CHECK(q.at("force_closure") == true);
    const Json& tc = rf.at("tendon");
    REQUIRE(tc.is_object());
    for (std::size_t k = 0; k < 2; ++k) {
      const double t1 = rf.at("joints_rad")[k][0], t2 = rf.at("joints_rad")[k][1];
      CHECK(t1 >= lo[0]);
      CHECK(t1 <= hi[0]);
      CHECK(t2 >= lo[1]);
      CHECK(t2 <= hi[1]);
      // the refinement moved the joints from the slice model's by delta_rad
      CHECK(t1 - g.at("joints_rad")[k][0].get<double>() == doctest::Approx(rf.at("delta_rad")[k][0].get<double>()));
      const double x = r1 * (t1 - open[0]) + r2 * (t2 - open[1]);
      CHECK(tc.at("displacement_m")[k].get<double>() == doctest::Approx(x).epsilon(1e-12));
      CHECK(tc.at("motor_rad")[k].get<double>() == doctest::Approx(x / spool).epsilon(1e-12));
      for (std::size_t jn = 0; jn < 2; ++jn) {
        const double th = rf.at("joints_rad")[k][jn];
        const long want = (tc.at("encoder_zero_raw")[2 * k + jn].get<long>() +
                           std::lround((th - open[jn]) * 16384 / (2 * pi)) + 16384 * 4) % 16384;
        CHECK(tc.at("encoder_counts")[2 * k + jn].get<long>() == want);
      }
    }
  }
  CHECK(contains(r.err, "refined     best 3 on the"));
#if defined(SLICEGRASP_HAVE_PLANJSON)
  {
    // The gripper driver reads the refined joints and tendon from the same file.
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("slicegrasp-cli-refined-" + std::to_string(::getpid()) + ".json")).string();
    std::ofstream(path) << r.out;
    const slicegrasp::gripper::PlannedGrasp pg = slicegrasp::gripper::load_planned_grasp(path, 2);
    std::remove(path.c_str());
    const Json& rf = j.at("grasps").at(1).at("refined");
    REQUIRE(pg.has_refined);
    for (std::size_t k = 0; k < 2; ++k) {
      CHECK(pg.refined_tendon_m[k] == rf.at("tendon").at("displacement_m")[k].get<double>());
      for (std::size_t jn = 0; jn < 2; ++jn) {
        CHECK(pg.refined_theta[k][jn] == rf.at("joints_rad")[k][jn].get<double>());
        CHECK(pg.theta[k][jn] == j.at("grasps").at(1).at("joints_rad")[k][jn].get<double>());
      }
    }
    // A damaged file is refused with the field named, not read into a distorted pose.
    const auto refused = [&](const Json& bad, const std::string& want) {
      std::ofstream(path) << bad.dump();
      std::string what;
      try {
        (void)slicegrasp::gripper::load_planned_grasp(path, 2);
      } catch (const std::runtime_error& e) {
        what = e.what();
      }
      std::remove(path.c_str());
      CAPTURE(what);
      CHECK(what.rfind(path + ": ", 0) == 0);
      CHECK(contains(what, want));
    };
    Json bad = j;
    bad["grasps"][1]["pose"]["R"][0] = 2.0;  // a scaled first row
    refused(bad, "grasp 2: pose R is not a rotation");
    bad = j;
    for (std::size_t i = 0; i < 3; ++i) bad["grasps"][1]["pose"]["R"][3 * i] = -bad["grasps"][1]["pose"]["R"][3 * i].get<double>();
    refused(bad, "grasp 2: pose R is not a rotation");  // mirrored: det -1
    bad = j;
    bad["scale"] = 0.0;
    refused(bad, "scale must be finite and > 0");
    bad = j;
    bad["scale"] = -1.0;
    refused(bad, "scale must be finite and > 0");
  }
#endif

  const Run n = run({"plan", kBottle, "--json", "-", "--best", "1", "--no-refine"});
  const Json jn = parse_plan(n);
  CHECK(jn.at("grasps").at(0).at("refined").is_null());
}

TEST_CASE("--metric volume, --best 3, --mu, --cone-edges: volume and q recomputed") {
  const Run r = run({"plan", kBottle, "--json", "-", "--metric", "volume", "--best", "3", "--mu",
                     "0.6", "--cone-edges", "4"});
  const Json j = parse_plan(r);
  CHECK(j.at("evaluation").at("metric") == "volume");
  CHECK(j.at("evaluation").at("mu") == 0.6);
  CHECK(j.at("evaluation").at("cone_edges") == 4);
  check_plan(j, 3);
}

TEST_CASE("--metric volume where the full hull is fragile: a sound plan, no grasp lost") {
  // On the bottle (mirror-symmetric contacts) rounding breaks the hull of some
  // grasps at cone-edge counts other than 4 and 8 (Hull6::compute) and at 3
  // (epsilon()). The hull then retries on a joggled copy (hull6.hpp): the plan
  // must succeed with every both-finger grasp evaluated and none skipped.
  struct Case {
    const char* metric;
    const char* edges;
  };
  for (const Case& c : {Case{"volume", "6"}, Case{"epsilon", "3"}}) {
    INFO("--metric " << c.metric << " --cone-edges " << c.edges);
    const Run r = run({"plan", kBottle, "--json", "-", "--metric", c.metric, "--best", "2",
                       "--cone-edges", c.edges});
    REQUIRE(r.code == 0);
    const Json j = parse_plan(r);
    check_plan(j, 2);
    const Json& s = j.at("summary");
    CHECK(s.at("hull_failures").get<std::size_t>() == 0);
    CHECK(s.at("hull_capacity_errors").get<std::size_t>() == 0);
    CHECK(s.at("evaluated").get<std::size_t>() == s.at("both_fingers").get<std::size_t>());
  }
}

TEST_CASE("--contact-model soft, --epsilon-threshold: apple.ply recomputed") {
  const Run r = run({"plan", kApple, "--json", "-", "--contact-model", "soft", "--best", "4",
                     "--epsilon-threshold", "0.3"});
  const Json j = parse_plan(r);
  CHECK(j.at("evaluation").at("contact_model") == "soft");
  CHECK(j.at("evaluation").at("wrenches_per_contact") == 10);
  CHECK(j.at("evaluation").at("epsilon_threshold") == 0.3);
  check_plan(j, 4);
}

TEST_CASE("--edge-angle reaches the slicing and is recorded; 90 is the default, every object normal kept") {
  const Json off = parse_plan(run({"plan", kBox, "--json", "-", "--no-refine"}));
  const Json on = parse_plan(run({"plan", kBox, "--json", "-", "--no-refine", "--edge-angle", "25"}));
  CHECK(off.at("parameters").at("slice").at("edge_angle_rad").get<double>() ==
        doctest::Approx(1.5707963267948966).epsilon(1e-7));
  CHECK(on.at("parameters").at("slice").at("edge_angle_rad").get<double>() ==
        doctest::Approx(25 * 3.14159265358979323846 / 180).epsilon(1e-7));
  check_plan(on, 5);
  // The same candidates and closings; only normals differ, so the quality does.
  CHECK(on.at("summary").at("tested") == off.at("summary").at("tested"));
  CHECK(on.at("summary").at("both_fingers") == off.at("summary").at("both_fingers"));
  // The box's edges: with 25 degrees some best contact's normal is no face's
  // normal (a box face's is +-x, +-y or +-z), without it none is.
  auto between_faces = [](const Json& j) {
    std::size_t n = 0;
    for (const Json& g : j.at("grasps")) {
      for (const Json& c : g.at("contacts")) {
        double m = 0;
        for (const Json& v : c.at("normal")) m = std::max(m, std::abs(v.get<double>()));
        n += m < 1 - 1e-6 ? 1 : 0;
      }
    }
    return n;
  };
  CHECK(between_faces(off) == 0);
  CHECK(between_faces(on) > 0);
  // And the refinement's: refined on the box's 12 triangles, most contacts of
  // the 25 degree plan press an edge on a link's face (31 of 40 measured;
  // 4 of 40 when the option did not reach the refinement), few of the
  // default's (4 of 35: triangles nearly edge-on to a solid).
  auto refined_between = [](const Json& j) {
    std::size_t n = 0, all = 0;
    for (const Json& g : j.at("grasps")) {
      for (const Json& c : g.at("refined").at("contacts")) {
        double m = 0;
        for (const Json& v : c.at("normal")) m = std::max(m, std::abs(v.get<double>()));
        n += m < 1 - 1e-6 ? 1 : 0;
        ++all;
      }
    }
    return std::make_pair(n, all);
  };
  const auto r_off = refined_between(parse_plan(run({"plan", kBox, "--json", "-"})));
  const auto r_on = refined_between(parse_plan(run({"plan", kBox, "--json", "-", "--edge-angle", "25"})));
  CHECK(r_off.second > 0);
  CHECK(4 * r_off.first < r_off.second);
  CHECK(2 * r_on.first > r_on.second);
}

TEST_CASE("--json FILE writes the file and prints the summary on stdout") {
  const fs::path out = fs::temp_directory_path() /
                       ("slicegrasp_cli_plan_" + std::to_string(static_cast<long long>(::getpid())) +
                        ".json");
  const Run r = run({"plan", kBottle, "--best", "1", "--json", out.string()});
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "tested"));
  CHECK(contains(r.out, "rank"));
  const Json j = Json::parse(slurp(out));
  CHECK(j.at("schema") == "slicegrasp.plan/1");
  CHECK(j.at("grasps").size() == 1);
  std::error_code ec;
  fs::remove(out, ec);
}

TEST_CASE("human output: summary lines and the ranked table") {
  const Run r = run({"plan", kBottle, "--best", "2", "--metric", "volume"});
  REQUIRE(r.code == 0);
  for (const char* part : {"class       1-D", "outcomes", "fingers collide", "tested      ",
                           "force closure", "found", "plan ", "per tested grasp",
                           "per found grasp", "rank", "epsilon", "vol/Vref", "stops"}) {
    CHECK_MESSAGE(contains(r.out, part), part);
  }
}

TEST_CASE("whole numbers are decimal: --best 010 is ten grasps, not eight") {
  // CLI11 converts integers in base 0: '010' was 8 and '08' an error naming no range.
  for (const char* v : {"010", "08"}) {
    CAPTURE(v);
    const Run r = run({"plan", kBottle, "--no-refine", "--best", v, "--json", "-"});
    REQUIRE_MESSAGE(r.code == 0, r.err);
    CHECK(Json::parse(r.out)["parameters"]["best_k"] == std::stoi(v));
  }
}

TEST_CASE("usage errors exit 2 with a message") {
  struct Bad {
    std::vector<std::string> args;
    const char* says;
  };
  const Bad cases[] = {
      {{"plan", kBottle, "--frobnicate"}, "--frobnicate"},
      {{"plan", kBottle, "--best", "0"}, "--best"},
      {{"plan", kBottle, "--best", "17"}, "--best"},
      {{"plan", kBottle, "--mu", "-1"}, "--mu"},
      {{"plan", kBottle, "--mu", "nan"}, "--mu"},
      {{"plan", kBottle, "--mu", "1e155"}, "kMaxFriction"},
      {{"plan", kBottle, "--cone-edges", "2"}, "--cone-edges"},
      {{"plan", kBottle, "--metric", "area"}, "--metric"},
      {{"plan", kBottle, "--contact-model", "hard"}, "--contact-model"},
      {{"plan", kBottle, "--epsilon-threshold", "-0.5"}, "--epsilon-threshold"},
      {{"plan", kBottle, "--edge-angle", "90.5"}, "--edge-angle: 90.5 is outside [0, 90] (edge angle in degrees)"},
      {{"plan", kBottle, "--edge-angle", "-1"}, "--edge-angle"},
      {{"plan", kBottle, "--scale", "0"}, "--scale"},
      {{"plan", kBottle, "--spacing", "1e308"}, "--spacing: 1e308 is outside (0, 1e+06]"},  // was 0 points "at inf mm"
      {{"plan", kBottle, "--gripper", fs::temp_directory_path().string()}, "is a directory, not a gripper file"},
      {{"scan", kBottle, "--view", "0.3,0,0", "--seed", "-1"}, "--seed: '-1' is not a whole number from 0"},  // wrapped
      {{"scan", kBottle, "--view", "0.3,0,0", "--seed", "18446744073709551616"}, "is not a whole number from 0 to"},
      // one message style for every numeric option (io/options.hpp): CLI11's Range printed
      // "Value 200 not in range 1.000000 to 169.000000"
      {{"scan", kBottle, "--view", "0.3,0,0", "--fov", "200"}, "--fov: 200 is outside [1, 169] (vertical field of view"},
      {{"plan", kBottle, "--best", "+3"}, "--best: '+3' is not a whole number from 1 to 16 (number of grasps)"},
      {{"plan", kBottle, "--mu", "1e7"}, "--mu: 1e7 is outside (0, 1e+06] (friction coefficient, kMaxFriction)"},
      {{"plan", kBottle, "--scale", "1e-400"}, "--scale: '1e-400' is too small for a double, it underflows"},
      {{"plan", kBottle, "--mu", " 0.5"}, "--mu: ' 0.5' is not a finite number"},
      {{"scan", kBottle, "--view", "0.3,0,0", "--fov", "0x1p3"}, "--fov: '0x1p3' is not a finite number"},
      // sscanf's %d wrapped 4294967616 round to 320, after the mesh had loaded
      {{"scan", kBottle, "--view", "0.3,0,0", "--resolution", "4294967616x240"},
       "--resolution: '4294967616x240' is not WxH with each side a whole number from 1 to 4096"},
      {{"scan", kBottle, "--view", "0.3,0,0", "--resolution", " +320x 240"}, "is not WxH"},
      // interface names are checked at parsing (exit 2), before any socket: 'log' exited 1
      {{"log", "abcdefghijklmnop"}, "interface name 'abcdefghijklmnop' must have 1 to 15 characters"},
      {{"log", "replay", kBottle, "abcdefghijklmnop"}, "must have 1 to 15 characters"},
      {{"ctl", "abcdefghijklmnop", "status"}, "must have 1 to 15 characters"},
      {{"ctl", "can/0", "status"}, "may not hold white space, '/' or ':'"},
      {{"ctl", std::string(50, 'c'), "status"}, "'cccccccccccccccccccccccccccccccccccccccc... (50 characters)' must have 1 to 15"},
      // the user's token is shown cut to 40 characters and its length (shown_token)
      {{"plan", kBottle, "--mu", std::string(50, 'x')},
       "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx... (50 characters)' is not a finite number"},
      {{"plan", kBottle, "--spacing", "1" + std::string(60, '0')},
       "1000000000000000000000000000000000000000... (61 characters) is outside (0, 1e+06] (up-sampling spacing, "
       "metres, the widest object accepted)"},
      {{"log", "vcan0", "--rotate-time", std::string(50, 'z')},
       "'zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz... (50 characters)' is not a finite number (rotation period"},
      {{"log", "vcan0", "--rotate-time", "1e10"}, "1e10 is outside (0, 1e+09] (rotation period in seconds)"},
      {{"log", "vcan0", "--rotate-size", "-1"}, "'-1' is not a whole number from 4096 to"},
      {{"plan"}, "FILE"},
      {{"frobnicate"}, "unknown command"},
  };
  for (const Bad& b : cases) {
    std::string cmd;
    for (const std::string& a : b.args) cmd += " " + a;
    INFO("slicegrasp" << cmd);
    // std::initializer_list cannot be built from a vector: spell the arities.
    Run r;
    switch (b.args.size()) {
      case 1: r = run({b.args[0]}); break;
      case 2: r = run({b.args[0], b.args[1]}); break;
      case 3: r = run({b.args[0], b.args[1], b.args[2]}); break;
      case 4: r = run({b.args[0], b.args[1], b.args[2], b.args[3]}); break;
      case 6: r = run({b.args[0], b.args[1], b.args[2], b.args[3], b.args[4], b.args[5]}); break;
      default: FAIL("unexpected arity");
    }
    CHECK(r.code == 2);
    CHECK_MESSAGE(contains(r.err, b.says), "stderr: " << r.err);
    CHECK(r.out.empty());
  }
}

TEST_CASE("a gripper the refinement cannot close is refused by name, and --no-refine plans it") {
  // zero-thickness links: valid for the slice model, no body for the mesh
  // refinement (whose sweep used to step by zero and never end)
  const fs::path g = fs::temp_directory_path() / ("slicegrasp_flat_" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream o(g);
    o << R"({"finger": {"distal_thickness_m": 0}})";
  }
  Run r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--gripper", g.string()}, "timeout 120 ");
  CHECK(r.code == 2);
  CHECK_MESSAGE(contains(r.err, "the links must have a thickness > 0"), r.err);
  CHECK_MESSAGE(contains(r.err, "--no-refine"), r.err);
  r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--gripper", g.string(), "--no-refine"}, "timeout 120 ");
  CHECK(r.code == 0);
  r = run({"gripper", "--check", g.string()});
  CHECK(r.code == 0);
  CHECK_MESSAGE(contains(r.err, "valid"), r.err);
  CHECK_MESSAGE(contains(r.err, "note: the refinement on the mesh"), r.err);
  fs::remove(g);
}

#if defined(SLICEGRASP_MOCK) && defined(SLICEGRASP_GRIPPER)
TEST_CASE("slicegrasp-mock and slicegrasp-gripper check every value at parsing: exit 2, no bus opened") {
  // CLI11's Range and PositiveNumber let NaN (and inf) through, and the
  // mock's times had no check: each of these reached the node logic or the
  // client, or exited 3 failing to open the bus, instead of a usage error.
  struct Bad {
    const char* exe;
    std::vector<std::string> args;
    const char* says;
  };
  const Bad cases[] = {
      {SLICEGRASP_MOCK, {"--watchdog", "nan"}, "--watchdog: 'nan' is not a finite number (command watchdog"},
      {SLICEGRASP_MOCK, {"--drop", "nan"}, "--drop: 'nan' is not a finite number"},
      {SLICEGRASP_MOCK, {"--encoder-rate", "inf"}, "--encoder-rate: 'inf' is not a finite number"},
      {SLICEGRASP_MOCK, {"--delay-ms", "-5"}, "--delay-ms: -5 is outside [0, 10000]"},
      {SLICEGRASP_MOCK, {"--duration", "nan"}, "--duration: 'nan' is not a finite number"},
      {SLICEGRASP_MOCK, {"--silence-after", "inf"}, "--silence-after: 'inf' is not a finite number"},
      {SLICEGRASP_MOCK, {"--bus-off-for", "-1"}, "--bus-off-for: -1 is outside [0, 1e+09]"},
      {SLICEGRASP_MOCK, {"--fault-at", "1e400"}, "--fault-at: '1e400' is not a finite number"},
      {SLICEGRASP_MOCK, {"--scale", "-1"}, "--scale: -1 is outside [0, inf)"},
      {SLICEGRASP_MOCK, {"--stuck-encoder", "4"}, "--stuck-encoder: '4' is not a whole number from 0 to 3"},
      {SLICEGRASP_MOCK, {"--seed", "-1"}, "--seed: '-1' is not a whole number from 0"},
      {SLICEGRASP_MOCK, {"--if", "can/0"}, "--if: interface name 'can/0' may not hold white space"},
      {SLICEGRASP_GRIPPER, {"--plan", "p.json", "--timeout", "nan"}, "--timeout: 'nan' is not a finite number"},
      {SLICEGRASP_GRIPPER, {"--plan", "p.json", "--timeout", "inf"}, "--timeout: 'inf' is not a finite number"},
      {SLICEGRASP_GRIPPER, {"--plan", "p.json", "--rank", "0"}, "--rank: '0' is not a whole number from 1"},
      {SLICEGRASP_GRIPPER, {"--plan", "p.json", "--if", std::string(16, 'c')}, "must have 1 to 15 characters"},
  };
  for (const Bad& b : cases) {
    CAPTURE(b.says);
    const Run r = slicegrasp_test::run_cli(b.exe, b.args, "timeout 20 ");
    CHECK(r.code == 2);
    CHECK_MESSAGE(contains(r.err, b.says), r.err);
  }
  // The documented sentinels pass the checks: "< 0: never" and "0: the plan's" (then the
  // mock opens vcan0: 3 where the kernel has none, 0 after its 0.1 s where it has).
  const Run r = slicegrasp_test::run_cli(SLICEGRASP_MOCK, {"--silence-after", "-1", "--bus-off-at", "-1", "--scale", "0",
                                                           "--duration", "0.1"}, "timeout 20 ");
  CHECK_MESSAGE((r.code == 3 || r.code == 0), r.err);
}
#endif

namespace {
// The option rows of docs/cli.md's section whose heading starts with
// "## `HEADING", as trimmed cells from the option's cell on; in a table whose
// first column names the command (the log table), the rows of `command`.
std::vector<std::vector<std::string>> doc_rows(const std::string& doc, const std::string& heading,
                                               const std::string& command) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(doc);
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      in_section = line.rfind("## `" + heading, 0) == 0;
      continue;
    }
    if (!in_section || line.rfind("| ", 0) != 0) continue;
    std::vector<std::string> cells;
    std::size_t a = 1;
    for (std::size_t b; (b = line.find('|', a)) != std::string::npos; a = b + 1) {
      std::string c = line.substr(a, b - a);
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      cells.push_back(c);
    }
    if (cells.empty()) continue;
    if (cells[0].rfind("`-", 0) != 0) {  // a command column
      if (cells[0] != command || cells.size() < 2) continue;
      cells.erase(cells.begin());
    }
    rows.push_back(cells);
  }
  return rows;
}

// The options docs/cli.md's tables list for `command`: the backticked
// --names of each row's first cell (doc_rows()).
std::set<std::string> doc_options(const std::string& doc, const std::string& heading, const std::string& command) {
  std::set<std::string> out;
  for (const std::vector<std::string>& row : doc_rows(doc, heading, command)) {
    const std::string& cell = row[0];
    for (std::size_t p = 0; (p = cell.find("`--", p)) != std::string::npos;) {
      const std::size_t q = cell.find('`', p + 1);
      out.insert(cell.substr(p + 1, q - p - 1));
      p = q + 1;
    }
  }
  return out;
}

// The commands docs/cli.md documents: the executable, the arguments before
// --help, the section heading and (for the log table) the command column.
struct DocCommand {
  std::string exe;
  std::vector<std::string> args;
  std::string heading, command;
};

std::vector<DocCommand> documented_commands() {
  std::vector<DocCommand> commands = {
      {kCli, {"plan"}, "slicegrasp plan", ""},       {kCli, {"report"}, "slicegrasp report", ""},
      {kCli, {"gripper"}, "slicegrasp gripper", ""}, {kCli, {"scan"}, "slicegrasp scan", ""},
      {kCli, {"log"}, "slicegrasp log", "log"},      {kCli, {"log", "decode"}, "slicegrasp log", "log decode"},
      {kCli, {"log", "replay"}, "slicegrasp log", "log replay"},
      {kCli, {"ctl"}, "slicegrasp ctl", ""},
  };
#if defined(SLICEGRASP_MOCK) && defined(SLICEGRASP_GRIPPER)
  commands.push_back({SLICEGRASP_MOCK, {}, "slicegrasp-mock", ""});
  commands.push_back({SLICEGRASP_GRIPPER, {}, "slicegrasp-gripper", ""});
#endif
  return commands;
}

std::string help_of(const DocCommand& c) {
  std::vector<std::string> args = c.args;
  args.push_back("--help");
  const Run r = slicegrasp_test::run_cli(c.exe, args, "timeout 20 ");
  REQUIRE(r.code == 0);
  return r.out;
}

// A closed or open interval of numbers; `given` false when none was stated.
struct Interval {
  bool given = false;
  double lo = 0, hi = 0;
  bool lo_closed = false, hi_closed = false;
  std::string text() const {
    std::ostringstream o;
    o << (lo_closed ? '[' : '(') << lo << ", " << hi << (hi_closed ? ']' : ')');
    return given ? o.str() : "none";
  }
  bool operator==(const Interval& b) const {
    const auto same = [](double x, double y) { return x == y || std::abs(x - y) <= 1e-12 * std::abs(y); };
    return given == b.given && (!given || (same(lo, b.lo) && same(hi, b.hi) && lo_closed == b.lo_closed &&
                                           hi_closed == b.hi_closed));
  }
};

// A number as --help (1e+06, inf, 18446744073709551615) or the docs
// (1e6, 2^64-1) write it; false when `t` is not one.
bool parse_number(std::string t, double* v) {
  t.erase(0, t.find_first_not_of(' '));
  t.erase(t.find_last_not_of(' ') + 1);
  if (t == "inf") return *v = HUGE_VAL, true;
  if (t == "-inf") return *v = -HUGE_VAL, true;
  const std::size_t caret = t.find('^');
  if (caret != std::string::npos) {  // B^E or B^E-K
    double base = 0, e = 0, k = 0;
    const std::size_t minus = t.find('-', caret);
    if (!parse_number(t.substr(0, caret), &base) ||
        !parse_number(t.substr(caret + 1, minus == std::string::npos ? std::string::npos : minus - caret - 1), &e) ||
        (minus != std::string::npos && !parse_number(t.substr(minus + 1), &k))) {
      return false;
    }
    return *v = std::pow(base, e) - k, true;
  }
  if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '-' || t[0] == '.')) return false;
  std::size_t used = 0;
  try {
    *v = std::stod(t, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == t.size();
}

// "[a, b]", "(a, b]", ... starting at s[i]; false when it is not one.
bool parse_interval(const std::string& s, std::size_t i, Interval* out) {
  if (i >= s.size() || (s[i] != '[' && s[i] != '(')) return false;
  const std::size_t comma = s.find(',', i), end = s.find_first_of("])", i);
  if (comma == std::string::npos || end == std::string::npos || comma > end) return false;
  Interval v;
  v.given = true;
  v.lo_closed = s[i] == '[';
  v.hi_closed = s[end] == ']';
  if (!parse_number(s.substr(i + 1, comma - i - 1), &v.lo) || !parse_number(s.substr(comma + 1, end - comma - 1), &v.hi)) {
    return false;
  }
  *out = v;
  return true;
}

// What --help or docs/cli.md states of one option.
struct Stated {
  Interval range;
  std::set<std::string> choices;  // empty: none
  std::string default_value;      // empty: none stated as a literal
};

// The literal default a text states: "(default X)" with X up to ')', ';',
// ':' or a space ("(default: away from ...)" states none), or the quoted
// choice before it: "'auto' (default" or "`auto` (default".
std::string stated_default(const std::string& text) {
  const std::size_t at = text.find("(default");
  if (at == std::string::npos) return "";
  if (text.compare(at, 9, "(default ") == 0) {
    const std::size_t from = at + 9, to = text.find_first_of("); :", from);
    return text.substr(from, to == std::string::npos ? std::string::npos : to - from);
  }
  if (at >= 2 && (text[at - 2] == '\'' || text[at - 2] == '`')) {
    const std::size_t open = text.rfind(text[at - 2], at - 3);
    if (open != std::string::npos) return text.substr(open + 1, at - 3 - open);
  }
  return "";
}

// Every option --help lists (without --help): its range or choices (after
// the type's ':') and its default ("=X" after them, or "(default X)" in the
// description). CLI11 starts a description at column 30, on the option's
// line when its name and type end before, else on the next.
std::map<std::string, Stated> help_stated(const std::string& help) {
  std::map<std::string, Stated> out;
  std::istringstream in(help);
  std::string line, current, description;
  bool in_options = false;
  const auto finish = [&] {
    if (current.empty()) return;
    const std::string d = stated_default(description);
    if (!d.empty() && out[current].default_value.empty()) out[current].default_value = d;
    current.clear();
  };
  while (std::getline(in, line)) {
    if (line == "Options:" || line == "OPTIONS:") {
      in_options = true;
      continue;
    }
    if (!in_options) continue;
    if (!line.empty() && line[0] != ' ') break;
    std::size_t i = line.find_first_not_of(' ');
    if (i == std::string::npos) continue;
    if (line[i] != '-') {  // a wrapped description
      description += " " + line.substr(i);
      continue;
    }
    finish();
    if (line.compare(i, 3, "-o,") == 0) i += 3;
    if (line.compare(i, 3, "-h,") == 0 || line.compare(i, 2, "--") != 0) continue;
    std::size_t e = i + 2;
    while (e < line.size() && (std::isalnum(static_cast<unsigned char>(line[e])) || line[e] == '-')) ++e;
    current = line.substr(i, e - i);
    // Split at column 30 only where the name and type end before it (a type
    // "FLOAT:[-1e+09, 1e+09]" holds a space: its brackets must be closed).
    int open = 0;
    for (std::size_t k = 0; k < std::min<std::size_t>(30, line.size()); ++k) {
      open += (line[k] == '[' || line[k] == '(' || line[k] == '{') - (line[k] == ']' || line[k] == ')' || line[k] == '}');
    }
    const bool split = line.size() > 30 && line[29] == ' ' && line[30] != ' ' && open == 0;
    const std::string spec = line.substr(e, split ? 30 - e : std::string::npos);
    description = split ? line.substr(30) : "";
    Stated st;
    const std::size_t colon = spec.find(':');
    std::size_t after = std::string::npos;
    if (colon != std::string::npos && colon + 1 < spec.size()) {
      if (spec[colon + 1] == '{') {
        const std::size_t close = spec.find('}', colon);
        std::istringstream list(spec.substr(colon + 2, close - colon - 2));
        for (std::string w; std::getline(list, w, ',');) st.choices.insert(w);
        after = close + 1;
      } else if (parse_interval(spec, colon + 1, &st.range)) {
        after = spec.find_first_of("])", colon) + 1;
      } else {
        after = spec.find_first_of(" =", colon);
      }
    } else if (spec.find_first_not_of(' ') != std::string::npos) {
      after = spec.find_first_of(" =", spec.find_first_not_of(' '));
    }
    if (after != std::string::npos && after < spec.size() && spec[after] == '=') {
      const std::size_t end = spec.find(' ', after);
      st.default_value = spec.substr(after + 1, end == std::string::npos ? std::string::npos : end - after - 1);
    }
    out[current] = st;
  }
  finish();
  return out;
}

// The long options a --help lists under "Options:" (without --help).
std::set<std::string> help_options(const std::string& help) {
  std::set<std::string> out;
  for (const auto& entry : help_stated(help)) out.insert(entry.first);
  return out;
}

// The range an argument cell of docs/cli.md states: "a..b" (closed), "> a",
// ">= a", or an interval written out ("(0, 1e6]").
Interval doc_range(const std::string& cell) {
  Interval v;
  for (std::size_t i = 0; i < cell.size(); ++i) {
    if ((cell[i] == '[' || cell[i] == '(') && parse_interval(cell, i, &v)) return v;
  }
  const std::size_t dots = cell.find("..");
  if (dots != std::string::npos) {
    std::size_t a = cell.find_last_of(" ,", dots);
    a = a == std::string::npos ? 0 : a + 1;
    std::size_t b = cell.find_first_of(" ,", dots);
    if (parse_number(cell.substr(a, dots - a), &v.lo) &&
        parse_number(cell.substr(dots + 2, b == std::string::npos ? std::string::npos : b - dots - 2), &v.hi)) {
      v.given = v.lo_closed = v.hi_closed = true;
      return v;
    }
  }
  const std::size_t gt = cell.find('>');
  if (gt != std::string::npos) {
    const bool closed = gt + 1 < cell.size() && cell[gt + 1] == '=';
    std::size_t from = gt + (closed ? 2 : 1), to = cell.find_first_of(",(", from);
    if (parse_number(cell.substr(from, to == std::string::npos ? std::string::npos : to - from), &v.lo)) {
      v.given = true;
      v.lo_closed = closed;
      v.hi = HUGE_VAL;
      return v;
    }
  }
  return Interval{};
}

// Each option row of the command's docs/cli.md section (doc_rows()): the
// range and choices of its argument cell, the default of its meaning.
std::map<std::string, Stated> doc_stated(const std::string& doc, const std::string& heading, const std::string& command) {
  std::map<std::string, Stated> out;
  for (const std::vector<std::string>& cells : doc_rows(doc, heading, command)) {
    if (cells.size() < 3 || cells[0].rfind("`--", 0) != 0) continue;
    const std::string& name = cells[0];
    const std::string& arg = cells[1];
    Stated st;
    st.range = doc_range(arg);
    std::string words;  // "m, cm, mm" or "`auto`, `off`": a list of choices
    for (char ch : arg) {
      if (ch != '`') words += ch;
    }
    if (words.find(", ") != std::string::npos && words.find_first_of("0123456789<>=.") == std::string::npos &&
        words.find_first_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ") == std::string::npos) {
      std::istringstream list(words);
      for (std::string w; std::getline(list, w, ',');) {
        w.erase(0, w.find_first_not_of(' '));
        st.choices.insert(w);
      }
    }
    st.default_value = stated_default(cells[2]);
    out[name.substr(1, name.find('`', 1) - 1)] = st;
  }
  return out;
}

bool same_default(const std::string& a, const std::string& b) {
  double x = 0, y = 0;
  if (parse_number(a, &x) && parse_number(b, &y)) return x == y;
  return a == b;
}
}  // namespace

TEST_CASE("docs/cli.md lists exactly the options each command's --help lists") {
  const std::string doc = slurp(std::string(SLICEGRASP_SOURCE_DIR) + "/docs/cli.md");
  REQUIRE(!doc.empty());
  for (const DocCommand& c : documented_commands()) {
    const std::set<std::string> helped = help_options(help_of(c));
    const std::set<std::string> documented = doc_options(doc, c.heading, c.command);
    CAPTURE(c.heading);
    CAPTURE(c.command);
    CHECK(helped.size() >= 1);
    for (const std::string& o : helped) CHECK_MESSAGE(documented.count(o) == 1, "--help lists " << o << ", docs/cli.md does not");
    for (const std::string& o : documented) CHECK_MESSAGE(helped.count(o) == 1, "docs/cli.md lists " << o << ", --help does not");
  }
}

TEST_CASE("docs/cli.md states the range, the choices and the default each --help states") {
  const std::string doc = slurp(std::string(SLICEGRASP_SOURCE_DIR) + "/docs/cli.md");
  REQUIRE(!doc.empty());
  std::size_t ranges = 0, choices = 0, defaults = 0;
  for (const DocCommand& c : documented_commands()) {
    const std::map<std::string, Stated> helped = help_stated(help_of(c));
    const std::map<std::string, Stated> documented = doc_stated(doc, c.heading, c.command);
    for (const auto& [name, h] : helped) {
      const auto d = documented.find(name);
      if (d == documented.end()) continue;  // the names test reports it
      const std::string where = c.heading + (c.command.empty() ? "" : " (" + c.command + ")") + " " + name;
      CHECK_MESSAGE(h.range == d->second.range,
                    where << ": --help's range " << h.range.text() << ", docs/cli.md's " << d->second.range.text());
      CHECK_MESSAGE(h.choices == d->second.choices, where << ": --help and docs/cli.md list different choices");
      if (!h.default_value.empty()) {
        CHECK_MESSAGE(same_default(h.default_value, d->second.default_value),
                      where << ": --help's default '" << h.default_value << "', docs/cli.md's '"
                            << d->second.default_value << "'");
      }
      ranges += h.range.given, choices += !h.choices.empty(), defaults += !h.default_value.empty();
    }
  }
  MESSAGE(ranges << " ranges, " << choices << " choice lists and " << defaults << " defaults compared");
  CHECK(ranges >= 20);  // the parser found what the commands state
  CHECK(choices >= 8);
  CHECK(defaults >= 20);
}

TEST_CASE("docs/gripper.md shows exactly what gripper --print-default prints") {
  const std::string doc = slurp(std::string(SLICEGRASP_SOURCE_DIR) + "/docs/gripper.md");
  const std::size_t at = doc.find("```json\n{\n  \"schema\": \"slicegrasp.gripper/1\"");
  REQUIRE(at != std::string::npos);
  const std::size_t from = at + 8, to = doc.find("```", from);
  REQUIRE(to != std::string::npos);
  const Run g = slicegrasp_test::run_cli(kCli, {"gripper", "--print-default"});
  REQUIRE(g.code == 0);
  CHECK(doc.substr(from, to - from) == g.out);
}

TEST_CASE("output that cannot reach standard output is a failure (exit 1), not a silent loss") {
  const fs::path log = fs::temp_directory_path() / ("slicegrasp-cli-stdout-" + std::to_string(getpid()) + ".log");
  std::ofstream(log) << "(1700000000.000001) vcan0 123#00\n";
  const std::string decode = "log decode '" + log.string() + "'";
  for (const std::string& args :
       {std::string("gripper --print-default"), std::string("plan '" SLICEGRASP_SOURCE_DIR "/data/bottle.obj' --no-refine"),
        decode}) {
    CAPTURE(args);
    const std::string cmd = "'" + kCli + "' " + args + " >/dev/full 2>/dev/null";
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
  }
  fs::remove(log);
}

namespace {

// One command with an output that names a file it must not replace: `says`
// is the output's flag, `role` what the file is. Each case runs
// `plan`/`report`/`scan` with the options as given.
struct OutputClash {
  std::vector<std::string> args;
  const char* says;
};

// Runs each case; each must exit 2 naming the flag and `role`, and leave
// `kept` holding `content`.
void check_clashes(std::initializer_list<OutputClash> cases, const std::string& role, const fs::path& kept,
                   const std::string& content) {
  for (const OutputClash& c : cases) {
    const Run r = slicegrasp_test::run_cli(kCli, c.args, "timeout 120 ");
    CAPTURE(c.says);
    CHECK(r.code == 2);
    CHECK_MESSAGE(contains(r.err, std::string(c.says) + " "), r.err);
    CHECK_MESSAGE(contains(r.err, role), r.err);
    CHECK(slurp(kept) == content);  // untouched
  }
}

}  // namespace

TEST_CASE("no output overwrites an input or another output; pictures of one stem do not overwrite each other") {
  const fs::path dir = fs::temp_directory_path() / ("slicegrasp_outs_" + std::to_string(::getpid()));
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const fs::path in = dir / "a" / "bottle.obj";
  fs::copy_file(kBottle, in, fs::copy_options::overwrite_existing);
  fs::copy_file(kBottle, dir / "b" / "bottle.obj", fs::copy_options::overwrite_existing);
  fs::copy_file(kBottle, dir / "b" / "bottle_2.obj", fs::copy_options::overwrite_existing);
  check_clashes({{{"plan", in.string(), "--json", in.string()}, "--json"},
                 {{"plan", in.string(), "--jsonl", (dir / "a" / "." / "bottle.obj").string()}, "--jsonl"},
                 {{"report", in.string(), "--csv", in.string()}, "--csv"},
                 {{"scan", in.string(), "--view", "1,0,0", "--out", in.string()}, "--out"}},
                "is an input file", in, slurp(kBottle));
  const std::string same = (dir / "o.json").string();
  Run r = slicegrasp_test::run_cli(kCli, {"plan", in.string(), "--json", same, "--jsonl", same}, "timeout 120 ");
  CHECK(r.code == 2);
  CHECK_MESSAGE(contains(r.err, "--json and --jsonl name the same file"), r.err);
  r = slicegrasp_test::run_cli(
      kCli,
      {"plan", in.string(), (dir / "b" / "bottle.obj").string(), (dir / "b" / "bottle_2.obj").string(), "--no-refine",
       "--render", (dir / "pics").string()},
      "timeout 300 ");
  CHECK(r.code == 0);
  for (const char* name : {"bottle.slice.svg", "bottle.view.html", "bottle_2.slice.svg", "bottle_2.view.html",
                           "bottle_2_2.slice.svg", "bottle_2_2.view.html"}) {
    CHECK_MESSAGE(fs::exists(dir / "pics" / name), name);
  }
  fs::remove_all(dir);
}

TEST_CASE("a narrow object is pinched: the pool's twins in the summary and the JSON") {
  // A 30 mm x 150 mm cylinder (1-D): narrower than palm_grasp_min_width() (57.6 mm), so
  // every candidate has its pinch twin; with the palm on it no closing finger reaches it.
  const fs::path dir = fs::temp_directory_path() / ("slicegrasp_pinch_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path obj = dir / "rod.obj";
  std::ofstream(obj, std::ios::binary) << sgtest::rod_obj(0.015, 0.15, 32, 0.001, false, false);
  const Run t = run({"plan", obj.string(), "--no-refine"});
  INFO("stderr: " << t.err);
  REQUIRE(t.code == 0);
  CHECK(contains(t.out, "class       1-D"));
  const Json j = parse_plan(run({"plan", obj.string(), "--no-refine", "--json", "-"}));
  const std::size_t size = j.at("pool").at("size").get<std::size_t>();
  CHECK(size > 0);
  CHECK(j.at("pool").at("pinch_twins").get<std::size_t>() * 2 == size);
  CHECK(contains(t.out, std::to_string(size / 2) + " of them pinch twins"));
  CHECK(j.at("summary").at("found").get<std::size_t>() > 0);
  REQUIRE_FALSE(j.at("grasps").empty());
  for (const Json& g : j.at("grasps")) CHECK(g.at("pinch_twin").get<bool>());  // the palm grasps miss
  const Json b = parse_plan(run({"plan", kBottle, "--no-refine", "--json", "-"}));
  CHECK(b.at("pool").at("pinch_twins").get<std::size_t>() == 0);  // 70 mm across
  fs::remove_all(dir);
}

TEST_CASE("a mesh's points take its faces' normals: a rod of sliver triangles is grasped") {
  // A 10 mm rod, 200 mm long, meshed with 5 mm x 0.5 mm triangles: PCA of a
  // vertex's 12 nearest (all on its own ring) gives no usable normal, and the
  // rod had no grasp; its faces give the radial normal.
  const fs::path dir = fs::temp_directory_path() / ("slicegrasp_sliver_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path obj = dir / "rod.obj", cloud = dir / "rod.xyz";
  const std::string rod = sgtest::rod_obj(0.005, 0.2, 63, 0.005, true, false);
  std::ofstream(obj, std::ios::binary) << rod;
  std::ofstream(cloud, std::ios::binary) << sgtest::obj_vertices(rod);
  const Run t = run({"plan", obj.string(), "--no-refine"});
  INFO("stderr: " << t.err);
  REQUIRE(t.code == 0);
  CHECK(contains(t.out, "normals     the mesh's faces'"));
  CHECK(contains(t.err, "normals from the mesh's faces (area-weighted at each of its 2585 vertices; 1 closed surface, "
                        "0 of 5166 faces turned; "));
  const Json j = parse_plan(run({"plan", obj.string(), "--no-refine", "--json", "-"}));
  CHECK(j.at("object").at("normals") == "faces");
  CHECK(j.at("summary").at("force_closure").get<std::size_t>() > 0);
  CHECK(j.at("summary").at("found").get<std::size_t>() > 0);
  const Json e = parse_plan(run({"plan", obj.string(), "--no-refine", "--json", "-", "--mesh-normals", "estimate"}));
  CHECK(e.at("object").at("normals") == "contacts");
  // Open (no caps), the faces do not tell which side is outside: no normals, as estimate.
  const fs::path open_obj = dir / "open.obj";
  std::ofstream(open_obj, std::ios::binary) << sgtest::rod_obj(0.005, 0.2, 63, 0.005, false, false);
  const Run o = run({"plan", open_obj.string(), "--no-refine", "--json", "-"});
  CHECK(contains(o.err, "the mesh's points carry no normals (the mesh is open (126 edges of one face only)"));
  CHECK(parse_plan(o).at("object").at("normals") == "contacts");
  // The same open rod with radial vertex normals in the file: they tell the
  // outside, and it is grasped (with the per-contact estimates it was not:
  // 0 found, 10 force closure of 240, measured).
  const fs::path vn_obj = dir / "open_vn.obj";
  std::ofstream(vn_obj, std::ios::binary)
      << sgtest::with_vertex_normals(sgtest::rod_obj(0.005, 0.2, 63, 0.005, false, false), sgtest::rod_normal);
  const Json fj = parse_plan(run({"plan", vn_obj.string(), "--no-refine", "--json", "-"}));
  CHECK(fj.at("object").at("normals") == "file");
  CHECK(fj.at("summary").at("found").get<std::size_t>() > 0);
  CHECK(parse_plan(run({"plan", vn_obj.string(), "--no-refine", "--json", "-", "--mesh-normals", "file"}))
            .at("object").at("normals") == "file");
  const Run faces = run({"plan", vn_obj.string(), "--no-refine", "--json", "-", "--mesh-normals", "faces"});
  CHECK(contains(faces.err, "the file's vertex normals are not used (--mesh-normals faces)"));
  CHECK(parse_plan(faces).at("object").at("normals") == "contacts");  // open: the faces cannot tell
  // The closed rod with inward vertex normals: its faces tell the outside, so
  // the default takes theirs and grasps it; --mesh-normals file keeps the
  // file's, with a warning.
  const fs::path in_obj = dir / "in_vn.obj";
  std::ofstream(in_obj, std::ios::binary) << sgtest::with_vertex_normals(
      sgtest::rod_obj(0.005, 0.2, 63, 0.005, true, false), [](double x, double y, double z) {
        std::array<double, 3> n = sgtest::rod_normal(x, y, z);
        for (double& c : n) c = -c;
        return n;
      });
  const Run in_auto = run({"plan", in_obj.string(), "--no-refine", "--json", "-"});
  CHECK(contains(in_auto.err, "the file's vertex normals point inward at 2459 of the 2585 vertices of its closed surfaces"));
  CHECK(contains(in_auto.err, "normals from the faces instead (--mesh-normals file to keep the file's)"));
  CHECK(parse_plan(in_auto).at("object").at("normals") == "faces");
  CHECK(parse_plan(in_auto).at("summary").at("found").get<std::size_t>() > 0);
  const Run in_file = run({"plan", in_obj.string(), "--no-refine", "--json", "-", "--mesh-normals", "file"});
  CHECK(in_file.code == 0);
  CHECK(contains(in_file.err, "warning: the file's vertex normals point inward at 2459 of the 2585"));
  CHECK(parse_plan(in_file).at("object").at("normals") == "file");
  const Run bad = run({"plan", obj.string(), "--mesh-normals", "vertex"});
  CHECK(bad.code == 2);
  CHECK(contains(bad.err, "--mesh-normals"));
  // A point cloud's own normals, and normals estimated for a cloud without them.
  const auto normals_of = [](const std::string& f) {
    return parse_plan(run({"plan", f, "--no-refine", "--json", "-"})).at("object").at("normals").get<std::string>();
  };
  CHECK(normals_of(std::string(SLICEGRASP_SOURCE_DIR) + "/data/mug.ply") == "file");
  CHECK(normals_of(cloud.string()) == "estimated");
  fs::remove_all(dir);
}

TEST_CASE("no output replaces a file the model refers to; an output is replaced only when it is complete") {
  const fs::path dir = fs::temp_directory_path() / ("slicegrasp_refs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path obj = dir / "bottle.obj", mtl = dir / "bottle.mtl";
  {
    std::ofstream o(obj, std::ios::binary);
    o << "mtllib bottle.mtl\nusemtl glass\n" << slurp(kBottle);
  }
  const std::string material = "newmtl glass\nKd 0.2 0.6 0.9\nd 0.5\n";
  {
    std::ofstream o(mtl, std::ios::binary);
    o << material;
  }
  // The material file is named only inside the OBJ: before, the output was
  // truncated before assimp read it, and the run exited 0 with the material lost.
  check_clashes({{{"plan", obj.string(), "--no-refine", "--json", mtl.string()}, "--json"},
                 {{"plan", obj.string(), "--no-refine", "--jsonl", (dir / "." / "bottle.mtl").string()}, "--jsonl"},
                 {{"report", obj.string(), "--markdown", mtl.string()}, "--markdown"},
                 {{"scan", obj.string(), "--view", "1,0,0", "--out", mtl.string()}, "--out"}},
                "is a file " + obj.string() + " reads", mtl, material);

  // The importer opens the material file before the model fails to load (three
  // copies of one point: a degenerate object). The check ran only after a
  // successful load, and --jsonl / --markdown then replaced the material.
  const fs::path bad = dir / "bad.obj";
  {
    std::ofstream o(bad, std::ios::binary);
    o << "mtllib bottle.mtl\nusemtl glass\nv 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n";
  }
  check_clashes({{{"plan", bad.string(), "--no-refine", "--jsonl", mtl.string()}, "--jsonl"},
                 {{"report", bad.string(), "--markdown", mtl.string()}, "--markdown"}},
                "is a file " + bad.string() + " reads", mtl, material);
  fs::remove(bad);

  // The pictures are outputs too: a model's material named like its picture, or
  // a --json path a picture also takes, were replaced with exit 0.
  const fs::path rdir = dir / "r";
  fs::create_directories(rdir);
  const fs::path robj = rdir / "m.obj", rmtl = rdir / "m.view.html";
  {
    std::ofstream o(robj, std::ios::binary);
    o << "mtllib m.view.html\nusemtl glass\n" << slurp(kBottle);
    std::ofstream(rmtl, std::ios::binary) << material;
  }
  check_clashes({{{"plan", robj.string(), "--no-refine", "--render", rdir.string()}, "--render"}},
                "is a file " + robj.string() + " reads", rmtl, material);
  const fs::path pics = dir / "pics";
  fs::create_directories(pics);
  Run rp = slicegrasp_test::run_cli(
      kCli, {"plan", kBottle, "--no-refine", "--render", pics.string(), "--json", (pics / "bottle.view.html").string()},
      "timeout 120 ");
  CHECK(rp.code == 2);
  CHECK_MESSAGE(contains(rp.err, "--json and --render name the same file"), rp.err);
  // an input named like a picture: the gripper file
  const fs::path gripper_pic = pics / "bottle.view.html";
  const Run g = slicegrasp_test::run_cli(kCli, {"gripper", "--print-default"});
  REQUIRE(g.code == 0);
  std::ofstream(gripper_pic, std::ios::binary) << g.out;
  const std::string gripper_text = g.out;
  check_clashes({{{"plan", kBottle, "--no-refine", "--gripper", gripper_pic.string(), "--render", pics.string()},
                  "--render"}},
                "is an input file", gripper_pic, gripper_text);
  fs::remove_all(rdir);
  fs::remove_all(pics);

  // A run that fails leaves an existing output as it was (it truncated it
  // before), and no temporary file behind.
  const fs::path kept = dir / "kept.json", broken = dir / "broken.obj";
  {
    std::ofstream(kept, std::ios::binary) << "earlier output\n";
    std::ofstream(broken, std::ios::binary) << "v 0 0 0\nv 1 0 0\nf 1 2\n";
  }
  Run r = slicegrasp_test::run_cli(kCli, {"plan", broken.string(), "--json", kept.string()}, "timeout 120 ");
  CHECK(r.code == 2);
  CHECK(slurp(kept.string()) == "earlier output\n");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK_MESSAGE(e.path().filename().string()[0] != '.', e.path().string());
    ++entries;
  }
  CHECK(entries == 4);

  // A complete output goes through a symbolic link to its target, keeps the
  // target's mode, and reaches every hard link of it.
  const fs::path link = dir / "link.json", other = dir / "other_name.json";
  const fs::perms mode = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read;
  fs::create_symlink(kept.filename(), link);
  fs::permissions(kept, mode);
  r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--no-refine", "--json", link.string()}, "timeout 120 ");
  CHECK(r.code == 0);
  CHECK(fs::is_symlink(link));
  CHECK(Json::parse(slurp(kept.string()))["file"] == kBottle);
  CHECK(fs::status(kept).permissions() == mode);
  fs::create_hard_link(kept, other);
  r = slicegrasp_test::run_cli(kCli, {"plan", kApple, "--no-refine", "--json", other.string()}, "timeout 120 ");
  CHECK(r.code == 0);
  CHECK(fs::hard_link_count(kept) == 2);
  CHECK(Json::parse(slurp(kept.string()))["file"] == kApple);
  CHECK(fs::status(other).permissions() == mode);
  // A device is written, not replaced.
  r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--no-refine", "--json", "/dev/null"}, "timeout 120 ");
  CHECK(r.code == 0);
  CHECK(fs::is_character_file("/dev/null"));
  // So is /dev/stdout when the shell appends it to a file: the earlier lines stay.
  const fs::path log = dir / "log.txt";
  std::ofstream(log, std::ios::binary) << "earlier line\n";
  const std::string cmd = "'" + kCli + "' plan '" + kBottle + "' --no-refine --json /dev/stdout >> '" + log.string() +
                          "' 2>/dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string appended = slurp(log.string());
  REQUIRE(appended.rfind("earlier line\n", 0) == 0);
  // then the JSON, and the summary the tool prints on the same stdout after it
  const std::size_t json_end = appended.find("\n}\n");
  REQUIRE(json_end != std::string::npos);
  const std::size_t json_begin = std::string("earlier line\n").size();
  CHECK(Json::parse(appended.substr(json_begin, json_end + 3 - json_begin))["file"] == kBottle);
  CHECK(contains(appended.substr(json_end), "file        " + kBottle));
  // A regular file under /dev (a tmpfs such as /dev/shm) is replaced, not appended to.
  if (fs::is_directory("/dev/shm")) {
    const std::string shm = "/dev/shm/slicegrasp_out_" + std::to_string(::getpid()) + ".json";
    for (int k = 0; k < 2; ++k) {
      r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--no-refine", "--json", shm}, "timeout 120 ");
      CHECK(r.code == 0);
    }
    CHECK(Json::parse(slurp(shm))["file"] == kBottle);  // one document
    fs::remove(shm);
  }
  // A name of 250 characters (NAME_MAX is 255): its temporary file is named
  // so it fits (".NAME.XXXXXX" would not).
  const fs::path long_name = dir / (std::string(245, 'n') + ".json");
  r = slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--no-refine", "--json", long_name.string()}, "timeout 120 ");
  CHECK_MESSAGE(r.code == 0, r.err);
  CHECK(Json::parse(slurp(long_name.string()))["file"] == kBottle);
  fs::remove_all(dir);
}

TEST_CASE("ctl execute refuses a plan's joint angle outside the limits before it opens the bus") {
  const fs::path dir = fs::temp_directory_path() / ("slicegrasp_ctlplan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string plan = (dir / "plan.json").string(), bad = (dir / "bad.json").string();
  REQUIRE(slicegrasp_test::run_cli(kCli, {"plan", kBottle, "--no-refine", "--json", plan}, "timeout 120 ").code == 0);
  std::ifstream in(plan);
  Json j = Json::parse(in);
  REQUIRE(j["grasps"].is_array());
  j["grasps"][0]["joints_rad"][0][0] = 1e9;
  {
    std::ofstream o(bad);
    o << j.dump();
  }
  // no such interface: only a check made before opening it can give exit 2 and this message
  const Run r = run({"ctl", "nosuch0", "execute", bad});
  CHECK(r.code == 2);
  CHECK_MESSAGE(contains(r.err, "finger 0 proximal joint 1e+09 rad is outside the gripper's limits"), r.err);
  fs::remove_all(dir);
}

TEST_CASE("a missing input file exits 2 naming the file") {
  const std::string missing = std::string(SLICEGRASP_SOURCE_DIR) + "/data/no_such_object.obj";
  const Run r = run({"plan", missing, "--json", "-"});
  CHECK(r.code == 2);
  CHECK(contains(r.err, missing));
  CHECK(contains(r.err, "no such file"));
  CHECK(r.out.empty());  // no JSON when there is no plan
}

TEST_CASE("a pool beyond the capacity exits 2 with a clear message") {
  // The bottle read as if in millimetres-as-metres: 220 m long, a 1-D pool of
  // about 132,000 candidates (kMaxPool is 16384).
  const Run r = run({"plan", kBottle, "--scale", "1000"});
  CHECK(r.code == 2);
  CHECK(contains(r.err, kBottle + ": grasp pool: "));
  CHECK(contains(r.err, "warning: the object is 220 m across"));
  CHECK(contains(r.err, "kMaxPool"));
  CHECK(contains(r.err, "16384"));
  CHECK(contains(r.err, "--units mm"));
}

TEST_CASE("--help and --version exit 0") {
  Run r = run({"--version"});
  CHECK(r.code == 0);
  r = run({"plan", "--help"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "--metric"));
  CHECK(contains(r.out, "--epsilon-threshold"));
}

}  // TEST_SUITE
