// host_tools/slicegrasp_main.cpp — the `slicegrasp` command line.
//
//   slicegrasp plan FILES... [--scale S | --units m|mm|cm] [--best K]
//                        [--metric epsilon|volume] [--mu MU] [--cone-edges M]
//                        [--contact-model point|soft] [--epsilon-threshold E]
//                        [--exact-quality] [--gripper FILE.json]
//                        [--no-refine] [--refine-tolerance M] [--point-radius M]
//                        [--edge-angle DEG]
//                        [--viewpoint X,Y,Z] [--complete auto|off]
//                        [--upsample auto|on|off] [--spacing M]
//                        [--mesh-normals auto|file|faces|estimate]
//                        [--json OUT | --jsonl OUT] [--shard I/N] [--render DIR]
//   slicegrasp report FILES... [--csv OUT] [--markdown OUT] [--jsonl OUT] [--shard I/N]
//   slicegrasp gripper --print-default | --check FILE.json
//   slicegrasp scan MESH --view X,Y,Z --out CLOUD.pcd [camera options]
//
// Loads an object (host_tools/io/pointcloud.hpp: load_object; prepare.hpp:
// down-/up-sampling, normals) and runs the core's whole planner,
// slicegrasp::plan() (plan.hpp): octree, PCA class, grasp pool, slicing contact
// search and the quality of eq. (4) on every both-finger candidate, keeping
// the best K. It prints a summary and a ranked table and, with --json, writes
// the plan as JSON (schema "slicegrasp.plan/1", described below and in
// host_tools/JSON_SCHEMA.md).
//
// Heap and exceptions stay at the edges (argument parsing, loading, printing).
// plan() runs on a static slicegrasp::PlannerStorage (about 212 MB of
// capacity, constructed on first use by placement new into a static buffer;
// with the loaded object's and the refinement's buffers the tool's .bss is
// about 376 MB; the untouched pages cost neither start-up time nor resident
// memory: a bottle plan peaks at about 31 MB), so the core itself allocates
// nothing.
//
// Exit status: 0 success, 2 usage error or an input it cannot plan on, 1 other failures.
//
// JSON (--json OUT, '-' = stdout; then the summary goes to stderr). SI units:
// metres, radians, seconds, newtons; wrench coordinates are dimensionless.
// Vectors are [x, y, z] in the object frame (the file's frame, scaled).
//   schema      "slicegrasp.plan/1"
//   version, file, scale (file units to metres)
//   object      {points, normals ("file" | "faces" | "estimated" | "contacts"), class ("1-D" | "2-D" | "3-D large" | "3-D small"),
//                centroid, axes [e1, e2, e3] (each a vector), eigenvalues (m^2),
//                box_aligned (ambiguous axes turned to the smallest box), extent_lo, extent_hi (along e1..e3 from the centroid), rho
//                (max distance of a point to the centroid), radius_about_e1,
//                radius_about_e3}
//   completion  null, or with --viewpoint on a cloud the box completion
//                (complete.hpp): {box_like, completed, reason, axes, lo, hi,
//                normal_fraction, surface_fraction, corner_ratio, faces_added,
//                points_added, spacing_m}
//   gripper     every field of GripperModel (gripper.hpp), name_unit:
//                {palm_width_m, palm_depth_m, palm_thickness_m,
//                 finger_spacing_m, finger {knuckle_height_m, knuckle_width_m,
//                 proximal_length_m, distal_length_m, link_width_m,
//                 proximal_thickness_m, distal_thickness_m,
//                 proximal_limits_rad [lo, hi], distal_limits_rad [lo, hi],
//                 open_proximal_rad, open_distal_rad}, tendon
//                 {proximal_pulley_radius_m, distal_pulley_radius_m,
//                 proximal_stiffness_nm_per_rad, distal_stiffness_nm_per_rad,
//                 proximal_preload_nm, distal_preload_nm, spool_radius_m}}
//   evaluation  what a grasp's quality depends on, besides its contacts:
//                {mu, cone_edges, contact_model ("point" | "soft"),
//                 torsion_radius_m, wrenches_per_contact, rho_m (torque
//                 scale), centre_of_gravity, cog_source ("centroid"),
//                 epsilon_threshold, metric ("epsilon" | "volume"),
//                 volume_reference (V_ref), distance_tolerance,
//                 closure_tolerance, exact_quality}
//   parameters  the other planner parameters (octree, classifier, pool,
//                slice), for reproducing the contacts
//   octree      {nodes, leaves, max_depth}
//   pool        {size, capacity (kMaxPool), by_sampler {sphere, cylinder, circle}, pinch_twins}
//   summary     {tested, evaluated, force_closure, found, hull_capacity_errors, hull_failures,
//                quality_shortcuts, two_pass,
//                candidates, both_fingers, one_finger, no_finger_contact,
//                empty_slice, start_collision, fingers_collide, enveloping,
//                fingertip, max_points_tested}
//   timing_s    {load, storage_init, plan, per_tested, per_found (null when
//                nothing was found)}
//   grasps      the best K, ranked (found first, then q descending):
//                {rank (1 = best), index (in the pool), sampler, pinch_twin, type, found,
//                 force_closure, q, epsilon, volume (raw 6-D volume, null when
//                 not computed: metric epsilon), volume_normalised (volume /
//                 V_ref, null likewise), x (the wrench term of q), d,
//                 wrench_rank (affine dimension of the wrench set), hull_joggle, wrenches,
//                 grasp_centre, pose {R (row-major, 9 numbers; columns are the
//                 gripper's x, y, z axes), t (palm centre)}, advance_m,
//                 joints_rad [[theta1, theta2] of finger 0, of finger 1],
//                 stops (same shape: "touched" | "reached limit" | "blocked" |
//                 "met other finger"), palm_contact, contacts [{link ("palm" |
//                 "proximal0" | "distal0" | "proximal1" | "distal1"), point
//                 (index among the loaded points), position, normal (outward
//                 unit), along_m, cone_u (the tangent u of the friction-cone
//                 edges, see JSON_SCHEMA.md)}],
//                 refined (null with --no-refine): the grasp closed with the
//                 real link solids on the mesh (refine_cli.hpp): {outcome, type,
//                 start, start_collider, backoff_m, pose, advance_m, joints_rad,
//                 delta_rad, max_abs_delta_rad, stops, palm_contact, contacts,
//                 quality {q, epsilon, force_closure, found, d,
//                 volume_normalised}, tendon {displacement_m, motor_rad,
//                 holding_tension_n, encoder_counts, encoder_zero_raw}}}
// Recomputing a grasp's quality needs only its contacts and `evaluation`:
// host_tools/JSON_SCHEMA.md gives the formulas.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include "canlog/commands.hpp"
#include "gripper_io.hpp"
#include "io/options.hpp"
#include "io/output_file.hpp"
#include "io/plural.hpp"
#include "io/pointcloud.hpp"
#include "io/same_file.hpp"
#include "io/shown.hpp"
#include "mesh_io.hpp"
#include "complete.hpp"
#include "prepare.hpp"
#include "refine_cli.hpp"
#include "render/render.hpp"
#include "report.hpp"
#include "scan.hpp"
#include "slicegrasp/gripper.hpp"
#include "slicegrasp/plan.hpp"
#include "slicegrasp/refine.hpp"
#include "slicegrasp/wrench.hpp"

#ifndef SLICEGRASP_VERSION
#define SLICEGRASP_VERSION "unknown"
#endif

namespace sg = slicegrasp;
namespace hostio = slicegrasp::hostio;

namespace {

// Capacities of the command line's planner.
constexpr std::size_t kMaxPoints = 2'000'000;
constexpr std::size_t kMaxNodes = 1'000'000;
constexpr std::size_t kMaxPool = 16384;  // the default pools hold < 400 candidates
constexpr std::size_t kMaxFacets = 65536;  // hull facets of one grasp
// Grasps of the two-pass plan's cache (1,732 B each; larger pools run one pass).
constexpr std::size_t kMaxCached = 1024;
static_assert(kMaxPool <= 65535, "GraspCandidate::index is 16 bits");
constexpr int kExitInput = 2;  // an input the tool cannot plan on (issue #7: exit 2)
constexpr int kExitUsage = 2;
constexpr double kPi = 3.14159265358979323846;
constexpr const char* kSchema = "slicegrasp.plan/1";

using Storage = sg::PlannerStorage<kMaxPoints, kMaxNodes, kMaxPool, kMaxFacets, kMaxCached>;

// The planner's storage, constructed on first use by placement new into a
// static buffer (never destroyed: the process ends with it). Its constructor
// writes only the pool's candidates (kMaxPool * 128 bytes) and the grasp
// cache (kMaxCached * 1,732 bytes), about 3.9 MB in all (a few ms, reported as
// "storage init"); the octree, slice and hull arrays stay untouched until
// plan() writes them, so `--help` or an 8-point file pays for nothing else.
Storage& storage() {
  alignas(Storage) static unsigned char raw[sizeof(Storage)];
  static Storage* const s = ::new (static_cast<void*>(raw)) Storage();
  return *s;
}

// The result (best K with their contacts: about 27 KB), also static.
sg::PlanResult& result() {
  static sg::PlanResult r;
  return r;
}

// Error of the planning stage (plan() failed): rethrown as a LoadError naming the file (exit 2).
struct PlanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- options ------------------------------------------------------------------

enum class ModelArg { kPoint, kSoft };

struct PlanArgs {
  std::vector<std::string> files;
  std::string gripper_file;     // --gripper FILE.json, or empty (default_gripper())
  std::string jsonl_out;        // --jsonl OUT: one compact plan per line per file
  std::string shard;            // --shard I/N, or empty
  std::string render_dir;       // --render DIR: pictures of the plan
  double scale = 1.0;
  std::string units;
  std::string json_out;
  unsigned best = 5;
  std::string metric = "epsilon";
  double mu = 0.5;
  unsigned cone_edges = 8;
  std::string contact_model = "point";
  double epsilon_threshold = 0.01;
  bool exact_quality = false;
  std::string viewpoint;        // "x,y,z" in metres (object frame), or empty
  std::string upsample = "auto";
  std::string mesh_normals = "auto";
  std::string complete = "auto"; // box completion of a single-view cloud (complete.hpp)
  double spacing = 0;
  bool no_refine = false;
  double refine_tolerance = 0.1e-3;
  double point_radius = 0.5e-3;
  double edge_angle_deg = 90;   // --edge-angle: 90 keeps every object normal
};

// Three finite numbers "x,y,z" (metres).
CLI::Validator xyz_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        std::string t = v;
        std::replace(t.begin(), t.end(), ',', ' ');
        std::istringstream s(t);
        double x[3];
        std::string rest;
        if (!(s >> x[0] >> x[1] >> x[2]) || (s >> rest) || !std::isfinite(x[0]) ||
            !std::isfinite(x[1]) || !std::isfinite(x[2])) {
          return "must be three finite numbers x,y,z (metres), got '" + hostio::shown_token(v) + "'";
        }
        return std::string();
      },
      "X,Y,Z", "");
}

// ---- the plan -----------------------------------------------------------------

std::string fixed(double v, int prec);

// Where the planned points' normals came from.
enum class NormalsSource {
  kContacts,   ///< none: the core estimates one at each contact
  kFaces,      ///< the mesh's oriented faces (prepare.hpp)
  kFile,       ///< the file's own
  kEstimated,  ///< estimated at every point of a cloud before planning
};

// JSON object.normals.
const char* to_string(NormalsSource n) {
  switch (n) {
    case NormalsSource::kFaces: return "faces";
    case NormalsSource::kFile: return "file";
    case NormalsSource::kEstimated: return "estimated";
    case NormalsSource::kContacts: break;
  }
  return "contacts";
}

// The summary's normals line.
const char* describe(NormalsSource n) {
  switch (n) {
    case NormalsSource::kFaces: return "the mesh's faces' (a vertex: the area-weighted mean of its faces')";
    case NormalsSource::kFile: return "the file's";
    case NormalsSource::kEstimated: return "estimated at every point from its nearest points";
    case NormalsSource::kContacts: break;
  }
  return "estimated at each contact from the nearest points";
}

struct Plan {
  hostio::LoadedPoints loaded;
  double scale = 1.0;
  std::vector<sg::Real> xyz;  // the points as sg::Real, when that is not double
  std::vector<sg::Real> normals;  // likewise, the normals
  sg::PointSet points;
  sg::GripperModel gripper;
  sg::PlanParams params;
  sg::OctreeStats octree;
  std::size_t by_sampler[3] = {0, 0, 0};
  std::size_t pinch_twins = 0;  // pool.hpp: candidates held at pinch_standoff()
  double t_load = 0, t_storage = 0, t_plan = 0;
  sg::cli::RefineOptions refine_options;
  sg::cli::RefineOutput refined;  // the best grasps refined on the mesh (issue #5)
  bool completion_tried = false;  // --viewpoint on a cloud, --complete auto
  hostio::BoxCompletion completion;  // complete.hpp
  NormalsSource normals_source = NormalsSource::kContacts;
};

// A pool grows with the object's size (1-D: one ring of candidates every 20 mm
// of length); an object metres long is most often a file in millimetres.
std::string units_hint(const sg::ObjectFrame& ob) {
  const double longest = ob.extent().maxCoeff();
  if (!(longest > 2.0)) return std::string();
  return "; the object is " + fixed(longest, 1) +
         " m long: if the file is in millimetres, use --units mm";
}

// What went wrong in a failed plan(), from how far it got: plan() runs
// analyse_object, the octree build and the pool, then per candidate the
// contact search (then `tested` counts it) and, for both-finger candidates,
// the evaluation (then `evaluated`, `hull_capacity_errors` or `hull_failures`
// counts it).
std::string plan_failure(sg::Status s, const Plan& p, sg::PlannerScratch& st,
                         const sg::PlanResult& r) {
  const std::string status = sg::to_string(s);
  const std::size_t n = p.loaded.count;
  if (r.tested == 0 && r.contacts.candidates == 0 && (r.pool_size == 0 || r.pool_size > kMaxPool ||
                                                      !st.octree.built())) {
    if (s == sg::Status::kCapacityExceeded) {
      if (!st.octree.built()) {
        return "octree build: capacity exceeded (limits: kMaxPoints = " +
               std::to_string(kMaxPoints) + " points, kMaxNodes = " + std::to_string(kMaxNodes) +
               " nodes)";
      }
      return "grasp pool: the " + std::string(sg::to_string(r.object.cls)) + " pool needs " +
             (r.pool_size == std::numeric_limits<std::size_t>::max() ? std::string("more than 10^18")
                                                                      : std::to_string(r.pool_size)) +
             " candidates, more than the command line's capacity of " + std::to_string(kMaxPool) +
             " (kMaxPool in host_tools/slicegrasp_main.cpp)" + units_hint(r.object);
    }
    if (s == sg::Status::kDegenerate) {
      return "classification: degenerate object (its " +
             hostio::count_text(n, "point has", "points have") + " no extent)";
    }
    return "planning failed before the contact search: " + status;
  }
  const bool in_evaluation =
      r.contacts.both_fingers > r.evaluated + r.hull_capacity_errors + r.hull_failures;
  const std::string which = r.failed_candidate != sg::PlanResult::kNoCandidate
                                ? "pool candidate " + std::to_string(r.failed_candidate)
                                : "a pool candidate";
  if (in_evaluation) {
    // A hull that breaks down or overflows is skipped and counted by plan();
    // only other errors (bad parameters) stop it here.
    return "quality evaluation of " + which + " failed: " + status + " (after " +
           std::to_string(r.tested) + " of " + std::to_string(r.pool_size) + " candidates)";
  }
  return "contact search of " + which + " failed: " + status;
}

// Runs plan() on the static storage; throws PlanError with a clear message.
void run_core(Plan& p) {
  const std::size_t n = p.loaded.count;
  if (n > kMaxPoints || p.loaded.xyz.size() != 3 * n) {  // the loader enforces it already
    throw PlanError(std::to_string(n) + " points exceed the capacity of " +
                    std::to_string(kMaxPoints) + " (kMaxPoints)");
  }
  const sg::Real* xyz = nullptr;
  if constexpr (std::is_same_v<sg::Real, double>) {
    xyz = p.loaded.xyz.data();
  } else {
    p.xyz.assign(p.loaded.xyz.begin(), p.loaded.xyz.end());
    xyz = p.xyz.data();
  }
  const sg::Real* normals = nullptr;
  if (p.loaded.normals.size() == 3 * n) {
    if constexpr (std::is_same_v<sg::Real, double>) {
      normals = p.loaded.normals.data();
    } else {
      p.normals.assign(p.loaded.normals.begin(), p.loaded.normals.end());
      normals = p.normals.data();
    }
  }
  p.points = sg::PointSet{xyz, normals, n, 3};

  auto t0 = Clock::now();
  // Through the public base: on PlannerStorage itself `octree` and `pool` are
  // ambiguous (its private arrays base has members of the same names).
  sg::PlannerScratch& st = storage();
  p.t_storage = seconds_since(t0);
  sg::PlanResult& r = result();

  t0 = Clock::now();
  const sg::Status s = sg::plan(p.points, p.gripper, p.params, st, &r);
  p.t_plan = seconds_since(t0);
  if (st.octree.built()) p.octree = st.octree.stats();

  if (!sg::ok(s)) throw PlanError(plan_failure(s, p, st, r));
  for (std::size_t i = 0; i < r.pool_size; ++i) {
    ++p.by_sampler[static_cast<int>(st.pool[i].sampler)];
    p.pinch_twins += st.pool[i].pinch_twin;
  }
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

const char* model_name(sg::ContactModel m) {
  return m == sg::ContactModel::kSoftFinger ? "soft" : "point";
}

std::string fixed(double v, int prec) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

std::string ms(double s) { return fixed(s * 1e3, 3) + " ms"; }
std::string us(double s) { return fixed(s * 1e6, 2) + " us"; }

void print_summary(std::ostream& o, const Plan& p) {
  const sg::PlanResult& r = result();
  const sg::ObjectFrame& ob = r.object;
  const sg::PoolSummary& s = r.contacts;
  const hostio::LoadedPoints& L = p.loaded;
  const sg::FrictionParams& fr = p.params.quality.friction;
  const bool volume = p.params.quality.metric == sg::QualityMetric::kVolume;
  const sg::Vec3 ext = ob.extent();
  o << "file        " << L.path << "\n";
  o << "            " << (L.format.empty() ? "unknown format" : L.format) << ", " << L.meshes
    << (L.meshes == 1 ? " mesh, " : " meshes, ") << L.faces << " faces, " << L.raw_vertices
    << " vertices" << (L.point_cloud ? " (point cloud)" : "") << ", scale " << p.scale
    << " to metres\n";
  o << "points      " << L.count << " distinct";
  const std::size_t distinct = L.loaded > 0 ? L.loaded : L.count;
  if (L.raw_vertices > distinct) o << " (" << (L.raw_vertices - distinct) << " duplicates removed)";
  if (distinct != L.count) o << ", " << distinct << " as loaded (see the notes above)";
  o << "\nnormals     " << describe(p.normals_source) << "\n";
  o << "class       " << sg::to_string(ob.cls)
    << (ob.box_aligned ? " (axes of near-equal eigenvalues turned to the smallest bounding box)" : "") << "\n";
  o << "extents     " << fixed(ext.x() * 1e3, 1) << " x " << fixed(ext.y() * 1e3, 1) << " x "
    << fixed(ext.z() * 1e3, 1) << " mm along e1, e2, e3\n";
  o << "rho         " << fixed(r.rho * 1e3, 1)
    << " mm (bounding sphere about the centre of gravity = centroid)\n";
  o << "octree      " << p.octree.nodes << " nodes, " << p.octree.leaves << " leaves, depth "
    << p.octree.max_depth << "\n";
  o << "pool        " << r.pool_size;
  {
    const char* sep = " (";
    for (int k = 0; k < 3; ++k) {
      if (p.by_sampler[k] == 0) continue;
      o << sep << sg::to_string(static_cast<sg::Sampler>(k)) << " " << p.by_sampler[k];
      sep = ", ";
    }
    if (r.pool_size > 0) o << ")";
  }
  o << " candidates";
  if (p.pinch_twins > 0) o << ", " << p.pinch_twins << " of them pinch twins";
  o << "\n";
  o << "outcomes    both fingers " << s.both_fingers << ", one finger " << s.one_finger
    << ", no finger contact " << s.no_finger_contact << ", empty slice " << s.empty_slice
    << ", start collision " << s.start_collision << ", fingers collide " << s.fingers_collide
    << "\n";
  o << "grasp type  enveloping " << s.enveloping << ", fingertip " << s.fingertip
    << "  (at most " << s.max_points_tested << " points tested per candidate)\n";
  o << "evaluation  metric " << sg::to_string(p.params.quality.metric) << ", mu " << fr.mu << ", "
    << fr.cone_edges << " cone edges, "
    << (fr.model == sg::ContactModel::kSoftFinger
            ? "soft finger (torsion radius " + fixed(fr.torsion_radius * 1e3, 1) + " mm)"
            : std::string("point contact with friction"))
    << ", epsilon threshold " << p.params.quality.epsilon_threshold << "\n";
  o << "tested      " << r.tested << ", evaluated " << r.evaluated << ", force closure "
    << r.force_closure << ", found " << r.found;
  if (r.hull_capacity_errors > 0) {
    o << ", hull capacity errors " << r.hull_capacity_errors << " (skipped: more than "
      << kMaxFacets << " facets)";
  }
  if (r.hull_failures > 0) {
    o << ", hull failures " << r.hull_failures << " (skipped: rounding broke the hull even after a joggle)";
  }
  o << "\n";
  o << "timing      load " << ms(p.t_load) << ", storage init " << ms(p.t_storage) << ", plan "
    << ms(p.t_plan) << " total\n";
  o << "            "
    << (r.tested > 0 ? us(p.t_plan / static_cast<double>(r.tested)) : std::string("n/a"))
    << " per tested grasp, "
    << (r.found > 0 ? us(p.t_plan / static_cast<double>(r.found)) : std::string("n/a"))
    << " per found grasp\n";

  if (r.num_best == 0) {
    o << "\nno candidate reached contacts on both fingers: no grasp to rank\n";
    return;
  }
  o << "\nbest " << r.num_best << " (found first, then Q; found: yes, fc = force closure below "
       "the threshold, no;\n      angles in degrees; stops: T touched, L reached limit, B blocked, "
       "M met other finger)\n";
  o << "  rank  index  sampler   type        found          Q    epsilon        d";
  if (volume) o << "   vol/Vref";
  o << "  f0.t1  f0.t2  f1.t1  f1.t2  stops  contacts\n";
  for (std::uint32_t k = 0; k < r.num_best; ++k) {
    const sg::RankedGrasp& g = r.best[k];
    const sg::GraspContacts& c = g.contacts;
    const sg::GraspQuality& q = g.quality;
    char line[320];
    std::snprintf(line, sizeof line, "  %4u  %5u  %-8s  %-10s  %-5s  %9.6f  %9.6f  %7.4f",
                  static_cast<unsigned>(k + 1), static_cast<unsigned>(g.candidate.index),
                  sg::to_string(g.candidate.sampler), sg::to_string(c.type),
                  q.found ? "yes" : (q.force_closure ? "fc" : "no"), q.q, q.epsilon, q.d);
    o << line;
    if (volume) {
      std::snprintf(line, sizeof line, "  %9.6f", q.volume_normalised);
      o << line;
    }
    std::snprintf(line, sizeof line, "  %5.1f  %5.1f  %5.1f  %5.1f  %s%s/%s%s  %8u\n",
                  deg(c.theta[0][0]), deg(c.theta[0][1]), deg(c.theta[1][0]), deg(c.theta[1][1]),
                  stop_code(c.stop[0][0]), stop_code(c.stop[0][1]), stop_code(c.stop[1][0]),
                  stop_code(c.stop[1][1]), static_cast<unsigned>(c.num_contacts));
    o << line;
  }
}

using Json = nlohmann::ordered_json;

Json vec(const sg::Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json gripper_json(const sg::GripperModel& g) { return hostio::gripper_to_json(g); }

// The tangent u of the cone edges at a contact, as the core's contact_wrenches()
// builds them: edge 0 is (n_in + mu u) / sqrt(1 + mu^2).
Json cone_u(const sg::Contact& c, const sg::Vec3& cog, sg::Real rho, const sg::FrictionParams& fr) {
  sg::Wrench w[32 + 2];  // the most a contact can have: 32 edges + 2 torsional
  if (!sg::ok(sg::contact_wrenches(c.position, c.normal, cog, rho, fr,
                                   sg::Span<sg::Wrench>(w, sizeof w / sizeof w[0])))) {
    return Json();
  }
  const sg::Vec3 n_in = -c.normal.normalized();
  const sg::Vec3 f0 = w[0].head<3>();
  sg::Vec3 u = (f0 * std::sqrt(sg::Real(1) + fr.mu * fr.mu) - n_in) / fr.mu;
  u.normalize();
  return vec(u);
}

Json to_json(const Plan& p) {
  const sg::PlanResult& r = result();
  const sg::ObjectFrame& ob = r.object;
  const sg::PoolSummary& s = r.contacts;
  const sg::QualityParams& qp = p.params.quality;
  const sg::FrictionParams& fr = qp.friction;
  Json j;
  j["schema"] = kSchema;
  j["version"] = SLICEGRASP_VERSION;
  j["file"] = p.loaded.path;
  j["scale"] = p.scale;
  Json o;
  o["points"] = ob.num_points;
  o["normals"] = to_string(p.normals_source);
  o["class"] = sg::to_string(ob.cls);
  o["centroid"] = vec(ob.centroid);
  o["axes"] = Json::array({vec(ob.axes.col(0)), vec(ob.axes.col(1)), vec(ob.axes.col(2))});
  o["eigenvalues"] = vec(ob.eigenvalues);
  o["box_aligned"] = ob.box_aligned;
  o["extent_lo"] = vec(ob.extent_lo);
  o["extent_hi"] = vec(ob.extent_hi);
  o["rho"] = ob.rho;
  o["radius_about_e1"] = ob.radius_about_e1;
  o["radius_about_e3"] = ob.radius_about_e3;
  j["object"] = o;
  if (p.completion_tried) {
    const hostio::BoxCompletion& c = p.completion;
    const auto row = [](const double* v) { return vec(sg::Vec3(v[0], v[1], v[2])); };
    j["completion"] = Json{{"box_like", c.box_like},
                           {"completed", c.completed},
                           {"reason", c.reason},
                           {"axes", Json::array({row(c.axes[0]), row(c.axes[1]), row(c.axes[2])})},
                           {"lo", row(c.lo)},
                           {"hi", row(c.hi)},
                           {"normal_fraction", c.normal_fraction},
                           {"surface_fraction", c.surface_fraction},
                           {"corner_ratio", c.corner_ratio},
                           {"faces_added", c.faces_added},
                           {"points_added", c.added},
                           {"spacing_m", c.spacing_m}};
  } else {
    j["completion"] = nullptr;
  }
  j["gripper"] = gripper_json(p.gripper);
  j["evaluation"] = Json{{"mu", fr.mu},
                         {"cone_edges", fr.cone_edges},
                         {"contact_model", model_name(fr.model)},
                         {"torsion_radius_m", fr.torsion_radius},
                         {"wrenches_per_contact", sg::wrenches_per_contact(fr)},
                         {"rho_m", r.rho},
                         {"centre_of_gravity", vec(r.cog)},
                         {"cog_source", p.params.use_cog_override ? "override" : "centroid"},
                         {"epsilon_threshold", qp.epsilon_threshold},
                         {"exact_quality", p.params.exact_quality},
                         {"metric", sg::to_string(qp.metric)},
                         {"volume_reference", sg::kWrenchVolumeRef},
                         {"distance_tolerance", qp.hull.distance_tolerance},
                         {"closure_tolerance", qp.hull.closure_tolerance}};
  const sg::PlanParams& pp = p.params;
  j["parameters"] = Json{
      {"best_k", pp.best_k},
      {"octree", Json{{"bucket_size", pp.octree.bucket_size},
                      {"min_extent_m", pp.octree.min_extent}}},
      {"classifier", Json{{"elongation_ratio", pp.classifier.elongation_ratio},
                          {"flatness_ratio", pp.classifier.flatness_ratio},
                          {"small_extent_ratio", pp.classifier.small_extent_ratio},
                          {"box_align", pp.classifier.box_align},
                          {"ambiguity_ratio", pp.classifier.ambiguity_ratio},
                          {"box_align_gain", pp.classifier.box_align_gain}}},
      {"pool", Json{{"sphere_step_rad", pp.pool.sphere_step},
                    {"sphere_rolls", pp.pool.sphere_rolls},
                    {"cylinder_step_rad", pp.pool.cylinder_step},
                    {"cylinder_axial_step_m", pp.pool.cylinder_axial_step},
                    {"circle_step_rad", pp.pool.circle_step},
                    {"small_rate_factor", pp.pool.small_rate_factor},
                    {"clearance_m", pp.pool.clearance},
                    {"standoff_m", pp.pool.standoff},
                    {"pinch_twins", pp.pool.pinch_twins}}},
      {"slice", Json{{"contact_tolerance_m", pp.slice.contact_tolerance},
                     {"normal_k", pp.slice.normal_k},
                     {"edge_angle_rad", pp.slice.edge_angle}}}};
  j["octree"] = Json{{"nodes", p.octree.nodes},
                     {"leaves", p.octree.leaves},
                     {"max_depth", p.octree.max_depth}};
  Json by = Json::object();
  for (int k = 0; k < 3; ++k) by[sg::to_string(static_cast<sg::Sampler>(k))] = p.by_sampler[k];
  j["pool"] = Json{{"size", r.pool_size}, {"capacity", kMaxPool}, {"by_sampler", by},
                   {"pinch_twins", p.pinch_twins}};
  j["summary"] = Json{{"tested", r.tested},
                      {"evaluated", r.evaluated},
                      {"force_closure", r.force_closure},
                      {"found", r.found},
                      {"hull_capacity_errors", r.hull_capacity_errors},
                      {"hull_failures", r.hull_failures},
                      {"quality_shortcuts", r.quality_shortcuts},
                      {"two_pass", r.two_pass},
                      {"candidates", s.candidates},
                      {"both_fingers", s.both_fingers},
                      {"one_finger", s.one_finger},
                      {"no_finger_contact", s.no_finger_contact},
                      {"empty_slice", s.empty_slice},
                      {"start_collision", s.start_collision},
                      {"fingers_collide", s.fingers_collide},
                      {"enveloping", s.enveloping},
                      {"fingertip", s.fingertip},
                      {"max_points_tested", s.max_points_tested}};
  j["timing_s"] = Json{
      {"load", p.t_load},
      {"storage_init", p.t_storage},
      {"plan", p.t_plan},
      {"per_tested", r.tested > 0 ? Json(p.t_plan / static_cast<double>(r.tested)) : Json()},
      {"per_found", r.found > 0 ? Json(p.t_plan / static_cast<double>(r.found)) : Json()}};
  Json grasps = Json::array();
  for (std::uint32_t k = 0; k < r.num_best; ++k) {
    const sg::RankedGrasp& g = r.best[k];
    const sg::GraspContacts& c = g.contacts;
    const sg::GraspQuality& q = g.quality;
    Json e;
    e["rank"] = k + 1;
    e["index"] = g.candidate.index;
    e["sampler"] = sg::to_string(g.candidate.sampler);
    e["pinch_twin"] = g.candidate.pinch_twin;
    e["type"] = sg::to_string(c.type);
    e["found"] = q.found;
    e["force_closure"] = q.force_closure;
    e["q"] = q.q;
    e["epsilon"] = q.epsilon;
    e["volume"] = q.volume_valid ? Json(q.volume) : Json();
    e["volume_normalised"] = q.volume_valid ? Json(q.volume_normalised) : Json();
    e["x"] = qp.metric == sg::QualityMetric::kEpsilon ? q.epsilon : q.volume_normalised;
    e["d"] = q.d;
    e["wrench_rank"] = q.rank;
    e["hull_joggle"] = q.hull_joggle;
    e["wrenches"] = q.wrenches;
    e["grasp_centre"] = vec(q.grasp_centre);
    Json R = Json::array();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) R.push_back(c.pose.R(row, col));
    }
    e["pose"] = Json{{"R", R}, {"t", vec(c.pose.t)}};
    e["advance_m"] = c.advance;
    e["joints_rad"] = Json::array({Json::array({c.theta[0][0], c.theta[0][1]}),
                                   Json::array({c.theta[1][0], c.theta[1][1]})});
    e["stops"] = Json::array({Json::array({sg::to_string(c.stop[0][0]), sg::to_string(c.stop[0][1])}),
                              Json::array({sg::to_string(c.stop[1][0]), sg::to_string(c.stop[1][1])})});
    e["palm_contact"] = c.palm_contact;
    Json cs = Json::array();
    for (std::size_t i = 0; i < c.num_contacts; ++i) {
      const sg::Contact& ct = c.contacts[i];
      cs.push_back(Json{{"link", sg::to_string(ct.link)},
                        {"point", ct.point},
                        {"position", vec(ct.position)},
                        {"normal", vec(ct.normal)},
                        {"along_m", ct.along},
                        {"cone_u", cone_u(ct, r.cog, r.rho, fr)}});
    }
    e["contacts"] = cs;
    e["refined"] = k < p.refined.grasps.size() ? sg::cli::refined_json(p.refined.grasps[k], p.refine_options)
                                               : Json();
    grasps.push_back(e);
  }
  j["grasps"] = grasps;
  return j;
}

// Writes to `f` and moves it into place when it is open (a file), else to
// standard output.
void write_json(const Json& j, hostio::OutputFile& f) {
  if (f.is_open()) {
    f.stream() << j.dump(2) << "\n";
    f.commit();
    return;
  }
  std::cout << j.dump(2) << "\n";
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("stdout: error while writing the JSON output");
}

// "x,y,z" (metres) into v; false for an empty string. The option's validator
// has checked the form.
bool parse_viewpoint(const std::string& text, double v[3]) {
  if (text.empty()) return false;
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream s(t);
  if (!(s >> v[0] >> v[1] >> v[2])) throw std::invalid_argument("--viewpoint: expected x,y,z");
  return true;
}

// Sets `plan`'s gripper, scale and parameters from the options.
void setup_plan(const PlanArgs& a, const sg::GripperModel& gripper, bool scale_given,
                bool units_given, Plan& plan) {
  plan.gripper = gripper;
  plan.scale = units_given ? hostio::unit_scale(a.units) : (scale_given ? a.scale : 1.0);
  sg::PlanParams& pp = plan.params;
  pp.best_k = a.best;
  sg::QualityParams& qp = pp.quality;
  qp.metric = a.metric == "volume" ? sg::QualityMetric::kVolume : sg::QualityMetric::kEpsilon;
  qp.friction.mu = a.mu;
  qp.friction.cone_edges = a.cone_edges;
  qp.friction.model =
      a.contact_model == "soft" ? sg::ContactModel::kSoftFinger : sg::ContactModel::kPointWithFriction;
  qp.epsilon_threshold = a.epsilon_threshold;
  pp.exact_quality = a.exact_quality;
  // 90 degrees is exactly kMaxEdgeAngle (off), not a rounding of it
  pp.slice.edge_angle = a.edge_angle_deg >= 90 ? sg::kMaxEdgeAngle
                                               : static_cast<sg::Real>(a.edge_angle_deg * kPi / 180);
  // The validators guarantee these; keep the core's own ranges as the last word.
  if (pp.best_k < 1 || pp.best_k > sg::kMaxBest || !(qp.friction.mu > 0) ||
      qp.friction.cone_edges < 3 || qp.friction.cone_edges > 32 ||
      !(qp.epsilon_threshold >= 0) || !std::isfinite(qp.epsilon_threshold) ||
      !(pp.slice.edge_angle >= 0 && pp.slice.edge_angle <= sg::kMaxEdgeAngle)) {
    throw std::invalid_argument("an option is out of range (see slicegrasp plan --help)");
  }
}

// Loads, prepares and plans `file` into `plan` (set up by setup_plan); the
// notes of the preparation go to `notes` as "CMD: FILE: note". Throws
// hostio::LoadError naming the file.
void plan_file(const PlanArgs& a, const std::string& file, bool units_known, Plan& plan,
               const char* cmd, std::ostream& notes) {
  hostio::LoadOptions opt;
  opt.scale = plan.scale;
  const auto t0 = Clock::now();
  plan.loaded = hostio::load_object(file, opt);
  hostio::PrepareOptions prep;
  prep.capacity = kMaxPoints;
  prep.finger_width = plan.gripper.finger.link_width;
  prep.upsample = a.upsample == "on"    ? hostio::Upsample::kOn
                  : a.upsample == "off" ? hostio::Upsample::kOff
                                        : hostio::Upsample::kAuto;
  prep.spacing = a.spacing;
  prep.mesh_normals = a.mesh_normals == "file"       ? hostio::MeshNormals::kFile
                       : a.mesh_normals == "faces"    ? hostio::MeshNormals::kFaces
                       : a.mesh_normals == "estimate" ? hostio::MeshNormals::kEstimate
                                                      : hostio::MeshNormals::kAuto;
  prep.units_given = units_known;
  const hostio::PrepareReport prepared = hostio::prepare(plan.loaded, prep);
  plan.normals_source = plan.loaded.normals.empty() ? NormalsSource::kContacts
                        : prepared.face_normals     ? NormalsSource::kFaces
                                                    : NormalsSource::kFile;
  double vp[3];
  const bool have_vp = parse_viewpoint(a.viewpoint, vp);
  if (have_vp) {
    // One view of the object: the classifier allows for the missing back half.
    plan.params.classifier.flatness_ratio = static_cast<sg::Real>(hostio::kSingleViewFlatnessRatio);
    plan.loaded.notes.push_back("single-view cloud (--viewpoint): PCA flatness ratio " +
                                fixed(hostio::kSingleViewFlatnessRatio, 1) +
                                " instead of 3 (one view sees at most half of the object)");
  }
  if (plan.loaded.point_cloud && plan.loaded.normals.empty()) {
    try {
      hostio::estimate_cloud_normals(plan.loaded, storage().octree, have_vp ? vp : nullptr,
                                     plan.params.slice.normal_k);
      plan.normals_source = NormalsSource::kEstimated;
    } catch (const std::runtime_error& e) {
      throw hostio::LoadError(file, e.what());
    }
  }
  if (have_vp && plan.loaded.point_cloud && a.complete == "auto") {
    // One view of a box shows no face opposite another: the box its seen
    // faces fix gets its hidden faces sampled (complete.hpp).
    hostio::BoxCompletionOptions bo;
    bo.capacity = kMaxPoints;
    plan.completion = hostio::complete_box_scan(plan.loaded, vp, bo);
    plan.completion_tried = true;
    const hostio::BoxCompletion& bc = plan.completion;
    plan.loaded.notes.push_back("box completion: " + bc.reason +
                                (bc.completed ? " (--complete off plans the view as seen)" : ""));
  }
  plan.t_load = seconds_since(t0);
  for (const std::string& note : plan.loaded.notes) {
    notes << "slicegrasp " << cmd << ": " << file << ": " << note << "\n";
  }
  try {
    run_core(plan);
  } catch (const PlanError& e) {
    throw hostio::LoadError(file, e.what());
  }
  // The best grasps refined on the mesh (issue #5; refine_cli.hpp).
  plan.refine_options.enabled = !a.no_refine;
  plan.refine_options.params.contact_tolerance = a.refine_tolerance;
  plan.refine_options.point_radius = a.point_radius;
  plan.refine_options.params.edge_angle = plan.params.slice.edge_angle;
  try {
    plan.refined = sg::cli::refine_best(plan.loaded.triangles, storage().octree, plan.gripper, plan.params,
                                        result(), storage(), plan.refine_options);
  } catch (const std::runtime_error& e) {
    // A dense cloud (e.g. one down-sampled to kMaxPoints) can exceed the
    // refinement's capacity; the slicing plan stands, unrefined, and says so.
    if (std::string(e.what()).find("capacity exceeded") == std::string::npos) {
      throw hostio::LoadError(file, e.what());
    }
    plan.refined = sg::cli::RefineOutput{};
    notes << "slicegrasp " << cmd << ": " << file << ": warning: refinement skipped, the plan is "
          << "unrefined (" << e.what() << ")\n";
  }
}

// No output may be an input or another output (`plan v.xyz --json v.xyz`
// would replace its input with the plan; two outputs of one file, one of them).
// "" (none) and "-" (stdout) are skipped. Throws std::invalid_argument (exit 2).
void check_outputs(const std::vector<std::string>& inputs,
                   const std::vector<std::pair<const char*, std::string>>& outputs) {
  const std::string clash = hostio::output_clash(inputs, "an input file", outputs, /*dash_is_stdout=*/true);
  if (!clash.empty()) throw std::invalid_argument(clash);
}

// Opens `path` for writing before any work, so an unwritable path fails
// first; the destination is replaced only by f.commit() (io/output_file.hpp),
// after the inputs were read. "-" and "" leave `f` closed.
void open_output(hostio::OutputFile& f, const std::string& path, const char* what) {
  if (path.empty() || path == "-") return;
  f.open(path, what);
}

// The files a model refers to (an OBJ's mtllib) are known only once the
// importer has opened them, whether the model then loads or not: no output
// may replace one of them either (mesh_io.hpp: importer_opened()). Run after
// each file, and before the outputs are committed. Throws
// std::invalid_argument (exit 2) naming the output and the model.
void check_outputs_read(const std::vector<std::pair<const char*, std::string>>& outputs) {
  for (const auto& [flag, path] : outputs) {
    if (path.empty() || path == "-") continue;
    if (const hostio::ImporterOpen* o = hostio::importer_opened(path)) {
      throw std::invalid_argument(std::string(flag) + " " + path + " is a file " + o->model + " reads");
    }
  }
}

// No picture may be an input, another output or a file a model reads (the
// inputs as one FileSet: a batch's pictures against its every input were
// O(files^2) stat calls).
void write_pictures(const std::string& dir, const std::string& file, const Plan& plan, std::ostream& o,
                    std::set<std::string>& used, const hostio::FileSet& inputs,
                    const std::vector<std::pair<const char*, std::string>>& outputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the pictures' directory: " + ec.message());
  const std::string base = fs::path(file).stem().string();
  std::string stem = base;
  for (int k = 2; !used.insert(stem).second; ++k) stem = base + "_" + std::to_string(k);
  sg::render::RenderInput in;
  in.points = plan.points;
  in.gripper = plan.gripper;
  in.result = &result();
  const sg::PlannerScratch& st = storage();
  in.pool = sg::Span<const sg::GraspCandidate>(st.pool.data, std::min(result().pool_size, st.pool.size));
  in.mu = plan.params.quality.friction.mu;
  in.title = fs::path(file).filename().string();
  const auto put = [&](const std::string& path, const std::string& text) {
    if (inputs.contains(path)) throw std::invalid_argument("--render " + path + " is an input file");
    std::vector<std::pair<const char*, std::string>> all = outputs;
    all.emplace_back("--render", path);
    check_outputs({}, all);
    check_outputs_read(all);
    hostio::OutputFile f;
    f.open(path, "picture");
    f.stream() << text;
    f.commit();
    o << "picture     " << path << "\n";
  };
  if (result().num_best > 0) put((fs::path(dir) / (stem + ".slice.svg")).string(), sg::render::slice_svg(in, 0));
  put((fs::path(dir) / (stem + ".view.html")).string(), sg::render::view_html(in));
}

sg::GripperModel gripper_of(const PlanArgs& a) {
  return a.gripper_file.empty() ? sg::default_gripper() : hostio::load_gripper(a.gripper_file);
}

std::vector<std::string> files_of(const PlanArgs& a) {
  return a.shard.empty() ? a.files : hostio::select_shard(a.files, hostio::parse_shard(a.shard));
}

int cmd_plan(const PlanArgs& a, bool scale_given, bool units_given) {
  const std::vector<std::string> files = files_of(a);
  if (files.size() > 1 && !a.json_out.empty()) {
    throw std::invalid_argument("--json takes one file; with " + std::to_string(files.size()) +
                                " files use --jsonl OUT (one plan per line)");
  }
  if (files.empty()) {
    std::cerr << "slicegrasp plan: shard " << a.shard << " holds none of the " << a.files.size()
              << " files: nothing to plan" << (a.json_out.empty() ? "" : " (no --json file written)") << "\n";
  }
  const sg::GripperModel gripper = gripper_of(a);
  std::vector<std::string> inputs = a.files;
  if (!a.gripper_file.empty()) inputs.push_back(a.gripper_file);
  const std::vector<std::pair<const char*, std::string>> outputs = {{"--json", a.json_out},
                                                                     {"--jsonl", a.jsonl_out}};
  check_outputs(inputs, outputs);
  std::set<std::string> picture_stems;
  const hostio::FileSet input_set(a.render_dir.empty() ? std::vector<std::string>{} : inputs);
  hostio::OutputFile json_file, jsonl_file;
  // An empty shard writes no --json (0 bytes is not JSON); its --jsonl is a valid empty file.
  if (!files.empty()) open_output(json_file, a.json_out, "JSON output");
  open_output(jsonl_file, a.jsonl_out, "JSON Lines output");
  std::ostream& jsonl = a.jsonl_out == "-" ? std::cout : jsonl_file.stream();
  const bool json_stdout = a.json_out == "-" || a.jsonl_out == "-";
  // With JSON on stdout the human summary goes to stderr, so stdout parses.
  std::ostream& human = json_stdout ? std::cerr : std::cout;
  int failed = 0;
  for (std::size_t k = 0; k < files.size(); ++k) {
    const std::string& file = files[k];
    Plan plan;
    setup_plan(a, gripper, scale_given, units_given, plan);
    if (files.size() > 1) human << (k > 0 ? "\n" : "") << "== " << file << "\n";
    try {
      plan_file(a, file, scale_given || units_given, plan, "plan", std::cerr);
      check_outputs_read(outputs);
    } catch (const hostio::LoadError& e) {
      check_outputs_read(outputs);  // the importer may have opened files before it failed
      if (files.size() == 1 && a.jsonl_out.empty()) throw;
      std::cerr << "slicegrasp plan: error: " << e.what() << "\n";
      ++failed;
      if (!a.jsonl_out.empty()) {
        jsonl << Json{{"schema", kSchema}, {"file", file}, {"error", e.problem()}}.dump() << "\n";
      }
      continue;
    }
    print_summary(human, plan);
    sg::cli::print_refined(human, plan.refined);
    if (!a.render_dir.empty()) write_pictures(a.render_dir, file, plan, human, picture_stems, input_set, outputs);
    if (!a.json_out.empty()) write_json(to_json(plan), json_file);
    if (!a.jsonl_out.empty()) {
      jsonl << to_json(plan).dump() << "\n";
      jsonl.flush();
      if (!jsonl) throw std::runtime_error(a.jsonl_out + ": error while writing the JSON Lines output");
    }
  }
  check_outputs_read(outputs);
  jsonl_file.commit();
  if (failed > 0 && files.size() > 1) {
    std::cerr << "slicegrasp plan: " << failed << " of " << files.size() << " files failed\n";
  }
  return failed > 0 ? kExitInput : 0;
}

struct ReportArgs {
  std::string csv_out, markdown_out;
};

int cmd_report(const PlanArgs& args, const ReportArgs& ra, bool scale_given, bool units_given) {
  // Table 1 is the slicing planner's: the mesh refinement (issue #5) is left out.
  PlanArgs a = args;
  a.no_refine = true;
  const std::vector<std::string> files = files_of(a);
  const sg::GripperModel gripper = gripper_of(a);
  std::vector<std::string> inputs = a.files;
  if (!a.gripper_file.empty()) inputs.push_back(a.gripper_file);
  const std::vector<std::pair<const char*, std::string>> outputs = {
      {"--csv", ra.csv_out}, {"--markdown", ra.markdown_out}, {"--jsonl", a.jsonl_out}};
  check_outputs(inputs, outputs);
  hostio::OutputFile csv_file, md_file, jsonl_file;
  open_output(csv_file, ra.csv_out, "CSV table");
  open_output(md_file, ra.markdown_out, "Markdown table");
  open_output(jsonl_file, a.jsonl_out, "JSON Lines output");
  const bool tty = ::isatty(2) == 1;
  std::vector<hostio::ReportRow> rows;
  std::ostringstream notes;  // kept off the progress bar's line, printed after it
  for (std::size_t k = 0; k < files.size(); ++k) {
    hostio::progress(std::cerr, tty, k, files.size(), files[k]);
    Plan plan;
    setup_plan(a, gripper, scale_given, units_given, plan);
    hostio::ReportRow row;
    row.file = files[k];
    try {
      plan_file(a, files[k], scale_given || units_given, plan, "report", notes);
      check_outputs_read(outputs);
      const sg::PlanResult& r = result();
      row.ok = true;
      row.points = plan.loaded.count;
      row.cls = sg::to_string(r.object.cls);
      row.tested = r.tested;
      row.found = r.found;
      row.plan_s = plan.t_plan;
      row.load_s = plan.t_load;
      if (jsonl_file.is_open()) jsonl_file.stream() << to_json(plan).dump() << "\n";
    } catch (const hostio::LoadError& e) {
      row.error = e.problem();
      notes << "slicegrasp report: error: " << e.what() << "\n";
      if (jsonl_file.is_open()) {
        jsonl_file.stream() << Json{{"schema", kSchema}, {"file", files[k]}, {"error", e.problem()}}.dump() << "\n";
      }
    }
    rows.push_back(row);
  }
  hostio::progress(std::cerr, tty, files.size(), files.size(), "done");
  std::cerr << notes.str();
  hostio::write_markdown(std::cout, rows);
  std::cout << "\n";
  hostio::write_csv(std::cout, rows);
  if (csv_file.is_open()) hostio::write_csv(csv_file.stream(), rows);
  if (md_file.is_open()) hostio::write_markdown(md_file.stream(), rows);
  check_outputs_read(outputs);  // also the files of models that failed to load
  for (hostio::OutputFile* f : {&csv_file, &md_file, &jsonl_file}) f->commit();
  std::size_t failed = 0;
  for (const hostio::ReportRow& r : rows) failed += r.ok ? 0 : 1;
  return failed > 0 ? kExitInput : 0;
}

struct ScanArgs {
  std::string mesh, out, view, target = "0,0,0", up = "0,0,1", resolution = "320x240", units;
  double fov = 45, noise = 0.0005, scale = 1.0;
  unsigned long long seed = 1;
};

int cmd_scan(const ScanArgs& a, bool scale_given, bool units_given) {
  hostio::ScanView v;
  parse_viewpoint(a.view, v.eye);
  parse_viewpoint(a.target, v.target);
  parse_viewpoint(a.up, v.up);
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(a.resolution.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
    throw std::invalid_argument("--resolution: expected WxH (e.g. 320x240), got '" + a.resolution + "'");
  }
  v.width = w;
  v.height = h;
  v.fov_y_deg = a.fov;
  v.noise_m = a.noise;
  v.seed = a.seed;
  hostio::LoadOptions opt;
  opt.scale = units_given ? hostio::unit_scale(a.units) : (scale_given ? a.scale : 1.0);
  check_outputs({a.mesh}, {{"--out", a.out}});
  const hostio::LoadedPoints L = hostio::load_object(a.mesh, opt);
  check_outputs_read({{"--out", a.out}});
  if (L.triangles.empty()) throw hostio::LoadError(a.mesh, "scan needs a mesh with faces (this file has no triangles)");
  const hostio::ScanResult r = hostio::simulate_scan(L.triangles, v);
  if (r.xyz.empty()) {
    throw hostio::LoadError(a.mesh, "the camera at " + a.view + " sees none of the object (check --view, --target, --fov)");
  }
  hostio::write_pcd(a.out, r, v.eye);
  std::cout << "scan        " << a.mesh << ": " << r.xyz.size() / 3 << " returns of " << r.rays() << " rays ("
            << v.width << "x" << v.height << ", fov " << v.fov_y_deg << " deg, noise " << v.noise_m * 1e3
            << " mm) -> " << a.out << "\n"
            << "            plan it with: slicegrasp plan " << a.out << " --viewpoint " << a.view << "\n";
  return 0;
}

int cmd_gripper(bool print_default, const std::string& check) {
  if (!check.empty()) {
    const sg::GripperModel g = hostio::load_gripper(check);
    std::cout << hostio::gripper_to_json(g, true).dump(2) << "\n";
    std::cerr << "slicegrasp gripper: " << check << ": valid\n";
    const char* why = nullptr;
    if (!sg::ok(sg::check_refine(g, sg::RefineParams{}, &why)) && why != nullptr)
      std::cerr << "slicegrasp gripper: " << check << ": note: the refinement on the mesh (on by default in plan) "
                << "refuses it: " << why << "; plan it with --no-refine\n";
    return 0;
  }
  if (!print_default) throw std::invalid_argument("gripper: give --print-default or --check FILE");
  std::cout << hostio::gripper_to_json(sg::default_gripper(), true).dump(2) << "\n";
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
      "Exit status: 0 success, 2 usage error or an input it cannot plan on, 1 other failures.");

  PlanArgs pa;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan grasps of one object: load it, classify it by PCA (1-D / 2-D / 3-D large / "
      "3-D small), sample the grasp pool, run the slicing contact search on every candidate, "
      "evaluate the quality Q = 1/(1+d) + x of every both-finger grasp and rank the best K.");
  plan->add_option("FILES", pa.files,
                   "Object files: meshes (OBJ, STL, PLY, OFF, or any other format assimp reads) or "
                   "point clouds (PCD, XYZ, PLY/OBJ/OFF with vertices only)")
      ->required();
  plan->add_option("--gripper", pa.gripper_file,
                   "Gripper description (JSON, docs/gripper.md; 'slicegrasp gripper "
                   "--print-default' writes the built-in one)")
      ->type_name("FILE.json");
  plan->add_option("--render", pa.render_dir,
                   "Write pictures to DIR: STEM.slice.svg (the best grasp's slice in the finger "
                   "plane) and STEM.view.html (a 3-D view to rotate, offline); a stem seen again in "
                   "the same run becomes STEM_2, STEM_3, ...")
      ->type_name("DIR");
  plan->add_option("--jsonl", pa.jsonl_out,
                   "Write each file's plan as one line of JSON (JSON Lines) to OUT ('-': stdout); "
                   "a file that fails gets a line {schema, file, error}")
      ->type_name("OUT");
  plan->add_option("--shard", pa.shard,
                   "Plan only shard I of N of the files (the k-th file, 0-based, is in shard "
                   "k mod N + 1); see docs/batch.md")
      ->type_name("I/N");
  CLI::Option* scale_opt =
      plan->add_option("--scale", pa.scale,
                       "Multiply every coordinate by S to get metres (default 1: file in metres)")
          ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), true, "file units to metres"))
          ->type_name("S");
  CLI::Option* units_opt =
      plan->add_option("--units", pa.units, "Units of the file's coordinates (default m)")
          ->check(CLI::IsMember({"m", "cm", "mm"}))
          ->type_name("UNIT");
  scale_opt->excludes(units_opt);
  plan->add_option("--best", pa.best,
                   "Keep and print the best K grasps, K = 1.." + std::to_string(sg::kMaxBest) +
                       " (default 5)")
      ->transform(hostio::whole_in(1, sg::kMaxBest, "number of grasps"))
      ->type_name("K");
  plan->add_option("--metric", pa.metric,
                   "Wrench-space term x of Q: 'epsilon' (Ferrari-Canny, default) or 'volume' "
                   "(hull volume / V_ref; builds the whole hull)")
      ->check(CLI::IsMember({"epsilon", "volume"}))
      ->type_name("METRIC");
  plan->add_option("--mu", pa.mu, "Coulomb friction coefficient, > 0 (default 0.5)")
      ->check(hostio::number_in(0.0, static_cast<double>(sg::kMaxFriction), true, "friction coefficient, kMaxFriction"))
      ->type_name("MU");
  plan->add_option("--cone-edges", pa.cone_edges,
                   "Edges of each linearised friction cone, 3..32 (default 8)")
      ->transform(hostio::whole_in(3, 32, "friction-cone edges"))
      ->type_name("M");
  plan->add_option("--contact-model", pa.contact_model,
                   "'point' (point contact with friction, default) or 'soft' (soft finger: "
                   "two torsional-friction wrenches per contact)")
      ->check(CLI::IsMember({"point", "soft"}))
      ->type_name("MODEL");
  plan->add_option("--epsilon-threshold", pa.epsilon_threshold,
                   "A force-closure grasp is 'found' when epsilon >= E, E >= 0 (default 0.01)")
      ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), false, "epsilon a found grasp needs"))
      ->type_name("E");
  plan->add_flag("--no-refine", pa.no_refine,
                 "Skip the refinement of the best grasps on the mesh (libccd; section III-D)");
  plan->add_option("--refine-tolerance", pa.refine_tolerance,
                   "Contact tolerance of the refinement in metres (default 0.0001)")
      ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), true, "refinement contact tolerance"))
      ->type_name("M");
  plan->add_option("--point-radius", pa.point_radius,
                   "Radius in metres of the spheres the refinement puts around a point cloud's points "
                   "(default 0.0005)")
      ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), true, "sphere radius around cloud points"))
      ->type_name("M");
  plan->add_option("--edge-angle", pa.edge_angle_deg,
                   "Contacts on edges: where the object's normal departs from the link face's by more "
                   "than DEG and its tangent plane cuts the link, an edge or corner of the object "
                   "presses on the face, and the contact takes the face's normal (the slicing, and the "
                   "refinement on a mesh's triangles; docs/design.md), 0..90 (default 90: every contact keeps the object's "
                   "normal)")
      ->check(hostio::number_in(0.0, 90.0, false, "edge angle in degrees"))
      ->type_name("DEG");
  plan->add_flag("--exact-quality", pa.exact_quality,
                 "Compute every grasp's epsilon exactly, also those that cannot enter the best K "
                 "(slower; the counts and the ranked grasps are the same)");
  plan->add_option("--viewpoint", pa.viewpoint,
                   "Sensor position x,y,z in metres (object frame): the normals estimated for a "
                   "point cloud without normals point toward it (default: away from the centroid)")
      ->check(xyz_validator())
      ->type_name("X,Y,Z");
  plan->add_option("--complete", pa.complete,
                   "With --viewpoint, on a point cloud: 'auto' (default) adds the hidden faces of a box "
                   "when the cloud is one view of a box; 'off' plans the view as seen")
      ->check(CLI::IsMember({"auto", "off"}))
      ->type_name("MODE");
  plan->add_option("--upsample", pa.upsample,
                   "Sample points on a mesh's triangles (with normals, see --mesh-normals): 'auto' "
                   "(default: when the vertex spacing exceeds the finger width), 'on' or 'off'")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->type_name("MODE");
  plan->add_option("--spacing", pa.spacing,
                   "Target spacing of the up-sampled points in metres (default: finger width / 4)")
      // no wider than the widest object prepare accepts: 1e308 squared was inf (0 points "at inf mm")
      ->check(hostio::number_in(0.0, hostio::kMaxExtent, true, "up-sampling spacing, metres, the widest object accepted"))
      ->type_name("M");
  plan->add_option("--mesh-normals", pa.mesh_normals,
                   "Normals of a mesh's points: 'file' takes the file's own vertex normals (OBJ vn, PLY "
                   "nx ny nz, glTF NORMAL; not STL's facet normals), with a warning where one points into a closed "
                   "surface; "
                   "'faces' takes them from the faces "
                   "(a vertex: the area-weighted mean of its faces'), each surface wound alike and turned "
                   "outward, when every surface is closed and orientable; 'auto' (default) is 'file' when the "
                   "file gives normals for every vertex, and none points into a closed surface or the faces do not "
                   "close the mesh, else 'faces'; "
                   "'estimate' leaves the points without "
                   "normals, and the planner estimates one at each contact from the 12 nearest points")
      ->check(CLI::IsMember({"auto", "file", "faces", "estimate"}))
      ->type_name("MODE");
  plan->add_option("--json", pa.json_out,
                   std::string("Also write the plan as JSON (schema ") + kSchema +
                       ", SI units; see host_tools/JSON_SCHEMA.md) to OUT; "
                       "'-' writes it to standard output and the summary to standard error")
      ->type_name("OUT");
  plan->footer(
      "Capacities: " + std::to_string(kMaxPoints) + " points (kMaxPoints), " +
      std::to_string(kMaxNodes) + " octree nodes, " + std::to_string(kMaxPool) +
      " pool candidates (kMaxPool), " + std::to_string(kMaxFacets) + " hull facets per grasp.\n"
      "Examples:\n"
      "  slicegrasp plan data/bottle.obj\n"
      "  slicegrasp plan scan.ply --units mm --best 10 --metric volume --json plan.json\n"
      "Exit status: 0 success, 2 usage error or an input it cannot plan on, 1 other failures.");

  PlanArgs ra_plan;
  ReportArgs ra;
  CLI::App* report = app.add_subcommand(
      "report", "Plan each file with the default settings and print the paper's Table 1 (tested "
                "grasps, found grasps, total time, time per found grasp) as Markdown and CSV");
  report->add_option("FILES", ra_plan.files, "Object files (as for plan)")->required();
  CLI::Option* r_scale = report->add_option("--scale", ra_plan.scale, "File units to metres")
                             ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), true, "file units to metres"))
                             ->type_name("S");
  CLI::Option* r_units = report->add_option("--units", ra_plan.units, "Units of the files (default m)")
                             ->check(CLI::IsMember({"m", "cm", "mm"}))
                             ->type_name("UNIT");
  r_scale->excludes(r_units);
  report->add_option("--gripper", ra_plan.gripper_file, "Gripper description (JSON)")->type_name("FILE.json");
  report->add_option("--csv", ra.csv_out, "Also write the CSV table to OUT")->type_name("OUT");
  report->add_option("--markdown", ra.markdown_out, "Also write the Markdown table to OUT")->type_name("OUT");
  report->add_option("--jsonl", ra_plan.jsonl_out, "Also write every plan as JSON Lines to OUT")->type_name("OUT");
  report->add_option("--shard", ra_plan.shard, "Only shard I of N of the files")->type_name("I/N");
  report->footer("A progress bar is drawn on standard error when it is a terminal.\n"
                 "Example: slicegrasp report data/*.obj data/*.ply --csv table1.csv");

  bool print_default = false;
  std::string gripper_check;
  CLI::App* gripper = app.add_subcommand("gripper", "The gripper description file (JSON, docs/gripper.md)");
  gripper->add_flag("--print-default", print_default,
                    "Write the built-in gripper (default_gripper()) as JSON to standard output");
  gripper->add_option("--check", gripper_check, "Read FILE.json, report the first invalid field, "
                                                "print it back with every field")
      ->type_name("FILE.json");

  ScanArgs sa;
  CLI::App* scan = app.add_subcommand(
      "scan", "Simulate one depth-camera view of a mesh (pinhole, range noise, self-occlusion) "
              "and write the cloud as PCD");
  scan->add_option("MESH", sa.mesh, "Mesh file (with faces)")->required();
  scan->add_option("--view", sa.view, "Camera position x,y,z, metres (object frame)")
      ->required()->check(xyz_validator())->type_name("X,Y,Z");
  scan->add_option("--target", sa.target, "Point the camera looks at (default 0,0,0)")
      ->check(xyz_validator())->type_name("X,Y,Z");
  scan->add_option("--up", sa.up, "Image up direction (default 0,0,1)")->check(xyz_validator())->type_name("X,Y,Z");
  scan->add_option("--resolution", sa.resolution, "Pixels WxH, each 1..4096 (default 320x240)")
      ->transform(hostio::resolution_in(4096, "pixels of the simulated depth image"))
      ->type_name("WxH");
  scan->add_option("--fov", sa.fov, "Vertical field of view, degrees (default 45)")
      ->check(hostio::number_in(1.0, 169.0, false, "vertical field of view, degrees"))->type_name("DEG");
  scan->add_option("--noise", sa.noise, "Range noise sigma, metres (default 0.0005)")
      ->check(hostio::number_in(0.0, 1.0, false, "range noise, metres"))->type_name("M");
  scan->add_option("--seed", sa.seed, "Seed of the noise, 0..2^64-1 (default 1)")
      ->transform(hostio::whole_in(0, std::numeric_limits<unsigned long long>::max(), "noise seed"))
      ->type_name("N");
  CLI::Option* s_scale = scan->add_option("--scale", sa.scale, "Mesh units to metres")
                             ->check(hostio::number_in(0.0, std::numeric_limits<double>::infinity(), true, "file units to metres"))->type_name("S");
  CLI::Option* s_units = scan->add_option("--units", sa.units, "Units of the mesh (default m)")
                             ->check(CLI::IsMember({"m", "cm", "mm"}))->type_name("UNIT");
  s_scale->excludes(s_units);
  scan->add_option("--out", sa.out, "Output cloud (organized binary PCD: the image, NaN where a ray saw nothing; VIEWPOINT = the camera)")->required()->type_name("CLOUD.pcd");

  slicegrasp::cli::CanTools can_tools(app);  // log, ctl (host_tools/canlog)
  // CLI11 reports a mistyped command as "A subcommand is required"; name it.
  const std::string first = argc > 1 ? argv[1] : "";
  if (argc > 1 && argv[1][0] != '-' && first != "plan" && first != "report" && first != "gripper" &&
      first != "scan" && !slicegrasp::cli::CanTools::is_command(argv[1])) {
    std::cerr << "slicegrasp: unknown command '" << argv[1]
              << "' (commands: plan, report, gripper, scan, log, ctl)\n"
              << "Run with --help for more information.\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  const std::string cmd = report->parsed()    ? "report"
                          : gripper->parsed() ? "gripper"
                          : scan->parsed()    ? "scan"
                          : can_tools.parsed() && !app.get_subcommands().empty() ? app.get_subcommands().front()->get_name()
                                              : "plan";
  // A summary or table that did not reach standard output (a full disk, a
  // closed pipe) is a failure, not a success with the output lost.
  auto stdout_checked = [&cmd](int rc) {
    errno = 0;
    // ferror too: a command that flushed stdout itself (the recorder, ctl
    // status) and failed left glibc's buffer empty, so this fflush "succeeds"
    if (std::cout.flush() && std::fflush(stdout) == 0 && !std::ferror(stdout)) return rc;
    std::cerr << "slicegrasp " << cmd << ": error: writing standard output failed"
              << (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()) << "\n";
    return rc == 0 ? 1 : rc;
  };
  if (can_tools.parsed()) return stdout_checked(can_tools.run());
  try {
    if (plan->parsed()) {
      return stdout_checked(cmd_plan(pa, scale_opt->count() > 0, units_opt->count() > 0));
    }
    if (report->parsed()) return stdout_checked(cmd_report(ra_plan, ra, r_scale->count() > 0, r_units->count() > 0));
    if (gripper->parsed()) return stdout_checked(cmd_gripper(print_default, gripper_check));
    if (scan->parsed()) return stdout_checked(cmd_scan(sa, s_scale->count() > 0, s_units->count() > 0));
  } catch (const hostio::LoadError& e) {
    std::cerr << "slicegrasp " << cmd << ": error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "slicegrasp " << cmd << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    std::cerr << "slicegrasp " << cmd << ": error: out of memory\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "slicegrasp " << cmd << ": error: " << e.what() << "\n";
    return 1;  // not the input's fault (e.g. writing the output)
  }
  std::cerr << app.help();
  return kExitUsage;
}
