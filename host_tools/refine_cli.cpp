// The command line's refinement step: see refine_cli.hpp.
#include "refine_cli.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <new>
#include <sstream>
#include <stdexcept>

namespace slicegrasp {
namespace cli {
namespace {

using Json = nlohmann::ordered_json;
using Object = CollisionObject<kMaxRefineTriangles, kMaxRefineTriangles / 2>;
using Cull = CullStorage<kMaxRefineCulled>;

// Static storage built on first use (placement new: nothing is touched before).
Object& object() {
  alignas(Object) static unsigned char raw[sizeof(Object)];
  static Object* const o = ::new (static_cast<void*>(raw)) Object();
  return *o;
}
Cull& cull() {
  alignas(Cull) static unsigned char raw[sizeof(Cull)];
  static Cull* const c = ::new (static_cast<void*>(raw)) Cull();
  return *c;
}

Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json pair2(const Real a[2][2]) {
  return Json::array({Json::array({a[0][0], a[0][1]}), Json::array({a[1][0], a[1][1]})});
}
double deg(double rad) { return rad * 180.0 / 3.14159265358979323846; }

}  // namespace

RefineOutput refine_best(const std::vector<double>& triangles, const OctreeBase& points,
                         const GripperModel& gripper, const PlanParams& params, const PlanResult& result,
                         PlannerScratch& storage, const RefineOptions& options) {
  RefineOutput out;
  if (!options.enabled || result.num_best == 0) return out;
  const char* why = nullptr;
  if (!ok(check_refine(gripper, options.params, &why)) && why != nullptr) {
    throw std::runtime_error(std::string(why) + " (or plan with --no-refine)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  static std::vector<Real> soup;      // the triangle corners, outliving the object
  static std::vector<std::uint32_t> idx;
  Status s = Status::kOk;
  const std::size_t nt = triangles.size() / 9;
  if (nt > 0 && nt <= kMaxRefineTriangles) {
    soup.assign(triangles.begin(), triangles.end());
    idx.resize(3 * nt);
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
    TriangleMesh m;
    m.vertices.xyz = soup.data();
    m.vertices.count = 3 * nt;
    m.indices = idx.data();
    m.num_triangles = nt;
    s = object().build_mesh(m);
    if (!ok(s)) throw std::runtime_error(std::string("refinement: building the mesh failed: ") + to_string(s));
    out.surface = "mesh";
    out.triangles = nt;
  } else {
    if (nt > kMaxRefineTriangles) {
      out.note = std::to_string(nt) + " triangles exceed the refinement's capacity of " +
                 std::to_string(kMaxRefineTriangles) + " (kMaxRefineTriangles): refined on the points";
    }
    s = object().build_points(points, options.point_radius);
    if (!ok(s)) throw std::runtime_error(std::string("refinement: building the point spheres failed: ") + to_string(s));
    out.surface = "points";
  }
  out.grasps.resize(result.num_best);
  std::size_t n = 0;
  s = refine_plan(object(), gripper, params, result, options.params, options.calibration, storage, cull(),
                  Span<RefinedGrasp>(out.grasps.data(), out.grasps.size()), &n);
  if (!ok(s)) {
    throw std::runtime_error(std::string("refinement failed: ") + to_string(s) +
                             (s == Status::kCapacityExceeded
                                  ? " (more than " + std::to_string(kMaxRefineCulled) +
                                        " elements near one grasp: kMaxRefineCulled)"
                                  : std::string()));
  }
  out.grasps.resize(n);
  out.ran = true;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Json refined_json(const RefinedGrasp& r, const RefineOptions& options) {
  const GraspContacts& c = r.contacts;
  const RefineReport& rep = r.report;
  Json e;
  e["outcome"] = to_string(c.outcome);
  e["type"] = to_string(c.type);
  e["start"] = to_string(rep.start);
  e["start_collider"] = rep.start_collider == Solid::kNone ? Json() : Json(to_string(rep.start_collider));
  e["backoff_m"] = rep.backoff_m;
  Json R = Json::array();
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) R.push_back(c.pose.R(row, col));
  e["pose"] = Json{{"R", R}, {"t", vec(c.pose.t)}};
  e["advance_m"] = c.advance;
  e["joints_rad"] = pair2(c.theta);
  e["delta_rad"] = pair2(rep.delta_theta);
  e["max_abs_delta_rad"] = rep.max_abs_delta;
  e["stops"] = Json::array({Json::array({to_string(c.stop[0][0]), to_string(c.stop[0][1])}),
                            Json::array({to_string(c.stop[1][0]), to_string(c.stop[1][1])})});
  e["palm_contact"] = c.palm_contact;
  Json cs = Json::array();
  for (std::size_t i = 0; i < c.num_contacts; ++i) {
    const Contact& ct = c.contacts[i];
    cs.push_back(Json{{"link", to_string(ct.link)},
                      {"point", ct.point},
                      {"position", vec(ct.position)},
                      {"normal", vec(ct.normal)},
                      {"along_m", ct.along}});
  }
  e["contacts"] = cs;
  if (r.quality_valid) {
    const GraspQuality& q = r.quality;
    e["quality"] = Json{{"q", q.q},
                        {"epsilon", q.epsilon},
                        {"force_closure", q.force_closure},
                        {"found", q.found},
                        {"d", q.d},
                        {"volume_normalised", q.volume_valid ? Json(q.volume_normalised) : Json()}};
  } else {
    e["quality"] = Json();
    if (!ok(r.quality_status)) e["quality_error"] = to_string(r.quality_status);
  }
  if (r.tendon_valid) {
    const TendonCommand& t = r.tendon;
    Json counts = Json::array();
    for (int i = 0; i < 4; ++i) counts.push_back(t.encoder_counts[i]);
    Json zero = Json::array();
    for (int i = 0; i < 4; ++i) zero.push_back(options.calibration.zero_raw[i]);
    e["tendon"] = Json{{"displacement_m", Json::array({t.displacement_m[0], t.displacement_m[1]})},
                       {"motor_rad", Json::array({t.motor_rad[0], t.motor_rad[1]})},
                       {"holding_tension_n", Json::array({t.holding_tension_n[0], t.holding_tension_n[1]})},
                       {"encoder_counts", counts},
                       {"encoder_zero_raw", zero}};
  } else {
    e["tendon"] = Json();
  }
  return e;
}

void print_refined(std::ostream& o, const RefineOutput& out) {
  if (!out.ran) return;
  std::ostringstream h;
  h << std::fixed << std::setprecision(1) << out.seconds * 1e3;
  o << "refined     best " << out.grasps.size() << " on the "
    << (out.surface == "mesh" ? std::to_string(out.triangles) + " triangles" : std::string("points (spheres)"))
    << " with libccd, " << h.str() << " ms\n";
  if (!out.note.empty()) o << "            note: " << out.note << "\n";
  for (std::size_t i = 0; i < out.grasps.size(); ++i) {
    const RefinedGrasp& r = out.grasps[i];
    const GraspContacts& c = r.contacts;
    std::ostringstream l;
    l << std::fixed << std::setprecision(1);
    l << "  #" << (i + 1) << "  " << to_string(c.outcome);
    if (r.report.start != StartPose::kClear) {
      l << ", start " << to_string(r.report.start) << " (" << to_string(r.report.start_collider) << ", "
        << r.report.backoff_m * 1e3 << " mm)";
    }
    if (c.outcome == Outcome::kBothFingers) {
      l << "  joints " << deg(c.theta[0][0]) << "/" << deg(c.theta[0][1]) << " " << deg(c.theta[1][0]) << "/"
        << deg(c.theta[1][1]) << " deg (max change " << deg(r.report.max_abs_delta) << ")";
      if (r.quality_valid) l << std::setprecision(3) << "  Q " << r.quality.q << (r.quality.force_closure ? "" : " (no force closure)");
      if (r.tendon_valid) {
        l << std::setprecision(2) << "  tendon " << r.tendon.displacement_m[0] * 1e3 << "/"
          << r.tendon.displacement_m[1] * 1e3 << " mm";
      }
    }
    o << l.str() << "\n";
  }
}

}  // namespace cli
}  // namespace slicegrasp
