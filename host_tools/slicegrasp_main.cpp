// host_tools/slicegrasp_main.cpp — the `slicegrasp` command line.
//
//   slicegrasp plan FILE [--scale S | --units m|mm|cm] [--json OUT]
//
// Loads an object (host_tools/mesh_io.hpp), runs the core pipeline — octree,
// PCA class, grasp pool, slicing contact search — and prints a summary and,
// with --json, every both-finger candidate as JSON (schema "slicegrasp.plan/0").
//
// Heap and exceptions stay at the edges (argument parsing, loading, printing).
// Every buffer the core writes is in static storage (PlanStorage below), so the
// core calls themselves allocate nothing.
//
// Exit status: 0 success, 1 input or planning error, 2 usage error.
//
// JSON (--json OUT, '-' = stdout; then the summary goes to stderr). SI units:
// metres, radians, seconds. Vectors are [x, y, z] in the object frame.
//   schema     "slicegrasp.plan/0"
//   version, file, scale
//   object     {points, class ("1-D" | "2-D" | "3-D large" | "3-D small"),
//               centroid, axes [e1, e2, e3] (the principal axes, each a vector),
//               eigenvalues (m^2), extent_lo, extent_hi (along e1..e3 from the
//               centroid), rho, radius_about_e1, radius_about_e3}
//   octree     {nodes, leaves, max_depth}
//   pool       {size, by_sampler {sphere, cylinder, circle}}
//   summary    {candidates, both_fingers, one_finger, no_finger_contact,
//               empty_slice, start_collision, enveloping, fingertip,
//               max_slice_points}
//   timing_s   {load, octree_build, classification, pool, contact_search,
//               contact_search_per_candidate}
//   candidates every candidate whose outcome is "both fingers", in pool order:
//              {index, sampler, outcome, type ("enveloping" | "fingertip"),
//               advance_m, pose {R (row-major, 9 numbers; columns are the
//               gripper's x, y, z axes), t (palm centre)}, joints_rad
//               [[theta1, theta2] of finger 0, of finger 1], stops (same
//               shape: "touched" | "reached limit" | "blocked"), palm_contact,
//               contacts [{link ("palm" | "proximal0" | "distal0" |
//               "proximal1" | "distal1"), point (index among the loaded
//               points), position, normal (outward unit), along_m}]}
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mesh_io.hpp"
#include "slicegrasp/gripper.hpp"
#include "slicegrasp/octree.hpp"
#include "slicegrasp/pca.hpp"
#include "slicegrasp/pool.hpp"
#include "slicegrasp/slicing.hpp"

#ifndef SLICEGRASP_VERSION
#define SLICEGRASP_VERSION "unknown"
#endif

namespace sg = slicegrasp;
namespace hostio = slicegrasp::hostio;

namespace {

// Capacities of the command line's planner.
constexpr std::size_t kMaxPoints = 2'000'000;
constexpr std::size_t kMaxNodes = kMaxPoints / 2;
constexpr std::size_t kMaxPool = 65'535;  // GraspCandidate::index is 16 bits
constexpr int kExitInput = 1;
constexpr int kExitUsage = 2;
constexpr double kPi = 3.14159265358979323846;

// Static storage for up to N objects of T, constructed on demand: ensure(n)
// constructs the first n (placement new, no heap). A capacity that a plan does
// not use then costs neither start-up time nor resident memory (65,535
// GraspContacts are 94 MB).
template <typename T, std::size_t N>
class LazyArray {
 public:
  static constexpr std::size_t kCapacity = N;
  /// Constructs elements [constructed(), n) and returns the first. Precondition: n <= N.
  T* ensure(std::size_t n) {
    for (; constructed_ < n && constructed_ < N; ++constructed_) {
      ::new (static_cast<void*>(raw_ + constructed_ * sizeof(T))) T();
    }
    return data();
  }
  T* data() noexcept { return std::launder(reinterpret_cast<T*>(raw_)); }
  const T* data() const noexcept { return std::launder(reinterpret_cast<const T*>(raw_)); }
  const T& operator[](std::size_t i) const noexcept { return data()[i]; }
  std::size_t constructed() const noexcept { return constructed_; }

 private:
  alignas(T) unsigned char raw_[N * sizeof(T)];  // deliberately not initialised
  std::size_t constructed_ = 0;
};

// Everything the core reads or writes during a plan. One function-local static
// instance (see storage()), so `--help` does not pay for it. Nothing here is
// value-initialised beyond what the core's own constructors do.
struct PlanStorage {
  std::array<sg::Real, 3 * kMaxPoints> xyz;  // copied into before use
  sg::Octree<kMaxPoints, kMaxNodes> tree;
  LazyArray<sg::GraspCandidate, kMaxPool> pool;
  sg::SliceWorkspace<kMaxPoints> scratch;
  LazyArray<sg::GraspContacts, kMaxPool> results;
};

PlanStorage& storage() {
  static PlanStorage s;
  return s;
}

// Error of the planning stage (a core call failed): exit 1.
struct PlanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Plan {
  hostio::LoadedPoints loaded;
  double scale = 1.0;
  sg::PointSet points;
  sg::ObjectFrame object;
  sg::OctreeStats octree;
  std::size_t pool_size = 0;
  std::size_t by_sampler[3] = {0, 0, 0};
  sg::PoolSummary summary;
  double t_load = 0, t_octree = 0, t_classify = 0, t_pool = 0, t_contacts = 0;
};

void require(sg::Status s, const std::string& what) {
  if (!sg::ok(s)) throw PlanError(what + ": " + sg::to_string(s));
}

// The core pipeline, entirely on static storage.
void run_core(Plan& plan) {
  PlanStorage& st = storage();
  const std::size_t n = plan.loaded.count;
  if (n > kMaxPoints || plan.loaded.xyz.size() != 3 * n) {  // the loader enforces it already
    throw PlanError(std::to_string(n) + " points exceed the capacity of " +
                    std::to_string(kMaxPoints) + " (kMaxPoints)");
  }
  std::copy(plan.loaded.xyz.begin(), plan.loaded.xyz.end(), st.xyz.begin());
  plan.points = sg::PointSet{st.xyz.data(), nullptr, n, 3};
  const sg::GripperModel gripper = sg::default_gripper();

  auto t0 = Clock::now();
  const sg::Status sb = st.tree.build(plan.points, sg::OctreeParams{});
  plan.t_octree = seconds_since(t0);
  if (sb == sg::Status::kCapacityExceeded) {
    throw PlanError("octree build: capacity exceeded (limits: kMaxPoints = " +
                    std::to_string(kMaxPoints) + " points, kMaxNodes = " +
                    std::to_string(kMaxNodes) + " nodes)");
  }
  require(sb, "octree build");
  plan.octree = st.tree.stats();

  t0 = Clock::now();
  const sg::Status sa = sg::analyse_object(plan.points, gripper, sg::ClassifierParams{}, &plan.object);
  plan.t_classify = seconds_since(t0);
  if (sa == sg::Status::kDegenerate) {
    throw PlanError("classification: degenerate object (its " + std::to_string(n) +
                    (n == 1 ? " point has" : " points have") + " no extent)");
  }
  require(sa, "classification");

  // The pool's size first (an empty buffer: kCapacityExceeded with the size
  // needed), then the pool itself into that many constructed slots.
  t0 = Clock::now();
  std::size_t count = 0;
  sg::Status sp = sg::generate_pool(plan.object, gripper, sg::PoolParams{},
                                    sg::Span<sg::GraspCandidate>(), &count);
  if (sp == sg::Status::kOk || (sp == sg::Status::kCapacityExceeded && count <= kMaxPool)) {
    sp = sg::generate_pool(plan.object, gripper, sg::PoolParams{},
                           sg::Span<sg::GraspCandidate>(st.pool.ensure(count), count), &count);
  }
  plan.t_pool = seconds_since(t0);
  if (sp == sg::Status::kCapacityExceeded) {
    throw PlanError("grasp pool: " + std::to_string(count) + " candidates exceed the capacity of " +
                    std::to_string(kMaxPool) + " (kMaxPool)");
  }
  require(sp, "grasp pool");
  plan.pool_size = count;
  for (std::size_t i = 0; i < count; ++i) ++plan.by_sampler[static_cast<int>(st.pool[i].sampler)];

  sg::GraspContacts* results = st.results.ensure(count);
  t0 = Clock::now();
  const sg::Status sc = sg::find_contacts_for_pool(
      st.tree, gripper, sg::Span<const sg::GraspCandidate>(st.pool.data(), count),
      sg::SliceParams{}, st.scratch, sg::Span<sg::GraspContacts>(results, count), &plan.summary);
  plan.t_contacts = seconds_since(t0);
  require(sc, "contact search");
}

// ---- output -------------------------------------------------------------------

// Degrees for the table; values that print as -0.0 print as 0.0.
double deg(double rad) {
  const double d = rad * 180.0 / kPi;
  return std::abs(d) < 0.05 ? 0.0 : d;
}

const char* stop_code(sg::JointStop s) {
  switch (s) {
    case sg::JointStop::kTouched: return "T";
    case sg::JointStop::kReachedLimit: return "L";
    case sg::JointStop::kBlocked: return "B";
    case sg::JointStop::kMetOtherFinger: return "M";
  }
  return "?";
}

std::string fixed(double v, int prec) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

std::string ms(double s) { return fixed(s * 1e3, 3) + " ms"; }

void print_summary(std::ostream& o, const Plan& p) {
  const sg::ObjectFrame& ob = p.object;
  const sg::PoolSummary& s = p.summary;
  const hostio::LoadedPoints& L = p.loaded;
  const sg::Vec3 ext = ob.extent();
  o << "file        " << L.path << "\n";
  o << "            " << (L.format.empty() ? "unknown format" : L.format) << ", " << L.meshes
    << (L.meshes == 1 ? " mesh, " : " meshes, ") << L.faces << " faces, " << L.raw_vertices
    << " vertices" << (L.point_cloud ? " (point cloud)" : "") << ", scale " << p.scale
    << " to metres\n";
  o << "points      " << L.count << " distinct";
  if (L.raw_vertices != L.count) o << " (" << (L.raw_vertices - L.count) << " duplicates removed)";
  o << "\n";
  o << "class       " << sg::to_string(ob.cls) << "\n";
  o << "extents     " << fixed(ext.x() * 1e3, 1) << " x " << fixed(ext.y() * 1e3, 1) << " x "
    << fixed(ext.z() * 1e3, 1) << " mm along e1, e2, e3\n";
  o << "rho         " << fixed(ob.rho * 1e3, 1) << " mm (bounding sphere about the centroid)\n";
  o << "octree      " << p.octree.nodes << " nodes, " << p.octree.leaves << " leaves, depth "
    << p.octree.max_depth << "\n";
  o << "candidates  " << p.pool_size;
  {
    const char* sep = " (";
    for (int k = 0; k < 3; ++k) {
      if (p.by_sampler[k] == 0) continue;
      o << sep << sg::to_string(static_cast<sg::Sampler>(k)) << " " << p.by_sampler[k];
      sep = ", ";
    }
    if (p.pool_size > 0) o << ")";
  }
  o << "\n";
  o << "outcomes    both fingers " << s.both_fingers << ", one finger " << s.one_finger
    << ", no finger contact " << s.no_finger_contact << ", empty slice " << s.empty_slice
    << ", start collision " << s.start_collision << "\n";
  o << "grasp type  enveloping " << s.enveloping << ", fingertip " << s.fingertip
    << "  (largest slice " << s.max_slice_points << " points)\n";
  const double per = p.pool_size > 0 ? p.t_contacts / static_cast<double>(p.pool_size) : 0.0;
  o << "timing      load " << ms(p.t_load) << ", octree build " << ms(p.t_octree)
    << ", classification " << ms(p.t_classify) << ", pool " << ms(p.t_pool) << "\n";
  o << "            contact search " << ms(p.t_contacts) << " total, " << fixed(per * 1e6, 2)
    << " us per candidate\n";

  const PlanStorage& st = storage();
  std::size_t shown = 0;
  for (std::size_t i = 0; i < p.pool_size && shown < 10; ++i) {
    const sg::GraspContacts& r = st.results[i];
    if (r.outcome != sg::Outcome::kBothFingers) continue;
    if (shown == 0) {
      o << "\nfirst both-finger candidates (angles in degrees; stops: T touched, "
           "L reached limit, B blocked)\n";
      o << "  index  sampler   advance_mm  f0.theta1 f0.theta2 f1.theta1 f1.theta2  stops  "
           "contacts  type\n";
    }
    ++shown;
    char line[256];
    std::snprintf(line, sizeof line, "  %5u  %-8s  %10.2f  %9.1f %9.1f %9.1f %9.1f  %s%s/%s%s  %8u  %s\n",
                  static_cast<unsigned>(st.pool[i].index), sg::to_string(st.pool[i].sampler),
                  r.advance * 1e3, deg(r.theta[0][0]), deg(r.theta[0][1]), deg(r.theta[1][0]),
                  deg(r.theta[1][1]), stop_code(r.stop[0][0]), stop_code(r.stop[0][1]),
                  stop_code(r.stop[1][0]), stop_code(r.stop[1][1]),
                  static_cast<unsigned>(r.num_contacts), sg::to_string(r.type));
    o << line;
  }
  if (shown == 0) o << "\nno candidate reached contacts on both fingers\n";
}

using Json = nlohmann::ordered_json;

Json vec(const sg::Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json to_json(const Plan& p) {
  const sg::ObjectFrame& ob = p.object;
  const sg::PoolSummary& s = p.summary;
  const PlanStorage& st = storage();
  Json j;
  j["schema"] = "slicegrasp.plan/0";
  j["version"] = SLICEGRASP_VERSION;
  j["file"] = p.loaded.path;
  j["scale"] = p.scale;
  Json o;
  o["points"] = ob.num_points;
  o["class"] = sg::to_string(ob.cls);
  o["centroid"] = vec(ob.centroid);
  o["axes"] = Json::array({vec(ob.axes.col(0)), vec(ob.axes.col(1)), vec(ob.axes.col(2))});
  o["eigenvalues"] = vec(ob.eigenvalues);
  o["extent_lo"] = vec(ob.extent_lo);
  o["extent_hi"] = vec(ob.extent_hi);
  o["rho"] = ob.rho;
  o["radius_about_e1"] = ob.radius_about_e1;
  o["radius_about_e3"] = ob.radius_about_e3;
  j["object"] = o;
  j["octree"] = Json{{"nodes", p.octree.nodes},
                     {"leaves", p.octree.leaves},
                     {"max_depth", p.octree.max_depth}};
  Json by = Json::object();
  for (int k = 0; k < 3; ++k) by[sg::to_string(static_cast<sg::Sampler>(k))] = p.by_sampler[k];
  j["pool"] = Json{{"size", p.pool_size}, {"by_sampler", by}};
  j["summary"] = Json{{"candidates", s.candidates},
                      {"both_fingers", s.both_fingers},
                      {"one_finger", s.one_finger},
                      {"no_finger_contact", s.no_finger_contact},
                      {"empty_slice", s.empty_slice},
                      {"start_collision", s.start_collision},
                      {"enveloping", s.enveloping},
                      {"fingertip", s.fingertip},
                      {"max_slice_points", s.max_slice_points}};
  const double per = p.pool_size > 0 ? p.t_contacts / static_cast<double>(p.pool_size) : 0.0;
  j["timing_s"] = Json{{"load", p.t_load},
                       {"octree_build", p.t_octree},
                       {"classification", p.t_classify},
                       {"pool", p.t_pool},
                       {"contact_search", p.t_contacts},
                       {"contact_search_per_candidate", per}};
  Json cands = Json::array();
  for (std::size_t i = 0; i < p.pool_size; ++i) {
    const sg::GraspContacts& r = st.results[i];
    if (r.outcome != sg::Outcome::kBothFingers) continue;
    Json c;
    c["index"] = st.pool[i].index;
    c["sampler"] = sg::to_string(st.pool[i].sampler);
    c["outcome"] = sg::to_string(r.outcome);
    c["type"] = sg::to_string(r.type);
    c["advance_m"] = r.advance;
    Json R = Json::array();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) R.push_back(r.pose.R(row, col));
    }
    c["pose"] = Json{{"R", R}, {"t", vec(r.pose.t)}};
    c["joints_rad"] = Json::array({Json::array({r.theta[0][0], r.theta[0][1]}),
                                   Json::array({r.theta[1][0], r.theta[1][1]})});
    c["stops"] = Json::array({Json::array({sg::to_string(r.stop[0][0]), sg::to_string(r.stop[0][1])}),
                              Json::array({sg::to_string(r.stop[1][0]), sg::to_string(r.stop[1][1])})});
    c["palm_contact"] = r.palm_contact;
    Json cs = Json::array();
    for (std::size_t k = 0; k < r.num_contacts; ++k) {
      const sg::Contact& ct = r.contacts[k];
      cs.push_back(Json{{"link", sg::to_string(ct.link)},
                        {"point", ct.point},
                        {"position", vec(ct.position)},
                        {"normal", vec(ct.normal)},
                        {"along_m", ct.along}});
    }
    c["contacts"] = cs;
    cands.push_back(c);
  }
  j["candidates"] = cands;
  return j;
}

// Writes to `f` when it is open (a file), else to standard output.
void write_json(const Json& j, std::ofstream& f, const std::string& out) {
  std::ostream& o = f.is_open() ? static_cast<std::ostream&>(f) : std::cout;
  o << j.dump(2) << "\n";
  o.flush();
  if (f.is_open()) f.close();
  if (!o) throw std::runtime_error(out + ": error while writing the JSON output");
}

struct PlanArgs {
  std::string file;
  double scale = 1.0;
  std::string units;
  std::string json_out;
};

int cmd_plan(const PlanArgs& a, bool scale_given, bool units_given) {
  // Open the JSON output first, so an unwritable path fails before the work.
  std::ofstream json_file;
  if (!a.json_out.empty() && a.json_out != "-") {
    json_file.open(a.json_out, std::ios::binary | std::ios::trunc);
    if (!json_file) {
      throw std::runtime_error(a.json_out + ": cannot open for writing the JSON output");
    }
  }
  Plan plan;
  plan.scale = units_given ? hostio::unit_scale(a.units) : (scale_given ? a.scale : 1.0);
  hostio::LoadOptions opt;
  opt.scale = plan.scale;
  opt.max_points = kMaxPoints;
  opt.capacity_name = "kMaxPoints";
  const auto t0 = Clock::now();
  plan.loaded = hostio::load_points(a.file, opt);
  plan.t_load = seconds_since(t0);
  try {
    run_core(plan);
  } catch (const PlanError& e) {
    throw hostio::LoadError(a.file, e.what());
  }
  const bool json_stdout = a.json_out == "-";
  // With JSON on stdout the human summary goes to stderr, so stdout parses.
  print_summary(json_stdout ? std::cerr : std::cout, plan);
  if (!a.json_out.empty()) write_json(to_json(plan), json_file, a.json_out == "-" ? "stdout" : a.json_out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"slicegrasp " SLICEGRASP_VERSION
               " - object-slicing grasp planner for a two-finger underactuated gripper.\n"
               "Plans in fixed memory with the built-in gripper (default_gripper()).",
               "slicegrasp"};
  app.set_version_flag("--version", std::string(SLICEGRASP_VERSION), "Print the version and exit");
  app.require_subcommand(1);
  app.footer(
      "Run 'slicegrasp plan --help' for the planner's options.\n"
      "Exit status: 0 success, 1 input or planning error, 2 usage error.");

  PlanArgs pa;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan grasps of one object: load it, classify it by PCA (1-D / 2-D / 3-D large / "
      "3-D small), sample the grasp pool and run the slicing contact search on every candidate.");
  plan->add_option("FILE", pa.file,
                   "Object file: mesh (OBJ, STL, PLY, OFF, or any other format assimp reads) or "
                   "point cloud (PLY/OBJ with vertices only); all vertices become the points")
      ->required();
  CLI::Option* scale_opt =
      plan->add_option("--scale", pa.scale,
                       "Multiply every coordinate by S to get metres (default 1: file in metres)")
          ->check(CLI::Validator(
              [](std::string& v) -> std::string {
                std::size_t used = 0;
                double d = 0;
                try {
                  d = std::stod(v, &used);
                } catch (const std::exception&) {
                  used = 0;
                }
                if (used != v.size() || v.empty() || !std::isfinite(d) || !(d > 0.0)) {
                  return "must be a positive finite number, got '" + v + "'";
                }
                return std::string();
              },
              "POSITIVE", "positive finite number"))
          ->type_name("S");
  CLI::Option* units_opt =
      plan->add_option("--units", pa.units, "Units of the file's coordinates (default m)")
          ->check(CLI::IsMember({"m", "cm", "mm"}))
          ->type_name("UNIT");
  scale_opt->excludes(units_opt);
  plan->add_option("--json", pa.json_out,
                   "Also write the plan as JSON (schema slicegrasp.plan/0, SI units) to OUT; "
                   "'-' writes it to standard output and the summary to standard error")
      ->type_name("OUT");
  plan->footer(
      "Capacities: " + std::to_string(kMaxPoints) + " points (kMaxPoints), " +
      std::to_string(kMaxNodes) + " octree nodes, " + std::to_string(kMaxPool) +
      " candidates.\n"
      "Examples:\n"
      "  slicegrasp plan data/bottle.obj\n"
      "  slicegrasp plan scan.ply --units mm --json plan.json\n"
      "Exit status: 0 success, 1 input or planning error, 2 usage error.");

  // CLI11 reports a mistyped command as "A subcommand is required"; name it.
  if (argc > 1 && argv[1][0] != '-' && std::string(argv[1]) != "plan") {
    std::cerr << "slicegrasp: unknown command '" << argv[1] << "' (commands: plan)\n"
              << "Run with --help for more information.\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  try {
    if (plan->parsed()) {
      return cmd_plan(pa, scale_opt->count() > 0, units_opt->count() > 0);
    }
  } catch (const hostio::LoadError& e) {
    std::cerr << "slicegrasp plan: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "slicegrasp plan: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    std::cerr << "slicegrasp plan: error: out of memory\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "slicegrasp plan: error: " << e.what() << "\n";
    return kExitInput;
  }
  std::cerr << app.help();
  return kExitUsage;
}
