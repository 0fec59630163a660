// host_tools/gripper_io.cpp — see gripper_io.hpp.
#include "gripper_io.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mesh_io.hpp"

namespace slicegrasp {
namespace hostio {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One scalar field: its JSON path, where it lives, its closed range.
struct Field {
  const char* group;  // "" (top level), "finger" or "tendon"
  const char* key;
  Real GripperModel::*top;
  Real FingerModel::*finger;
  Real TendonModel::*tendon;
  double lo, hi;
  bool lo_open;  // lo excluded (> lo)
  const char* unit;
};

Field top(const char* key, Real GripperModel::*m, double lo, double hi, bool open, const char* unit) {
  return {"", key, m, nullptr, nullptr, lo, hi, open, unit};
}
Field fin(const char* key, Real FingerModel::*m, double lo, double hi, bool open, const char* unit) {
  return {"finger", key, nullptr, m, nullptr, lo, hi, open, unit};
}
Field ten(const char* key, Real TendonModel::*m, double lo, double hi, bool open, const char* unit) {
  return {"tendon", key, nullptr, nullptr, m, lo, hi, open, unit};
}

// Lengths up to 1 m, angles within [-pi, pi], stiffness up to 100 N m/rad,
// preloads up to 10 N m: beyond them a value is a typo (units), not a gripper.
const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      top("palm_width_m", &GripperModel::palm_width, 0, 1, true, "m"),
      top("palm_depth_m", &GripperModel::palm_depth, 0, 1, true, "m"),
      top("palm_thickness_m", &GripperModel::palm_thickness, 0, 1, false, "m"),
      top("finger_spacing_m", &GripperModel::finger_spacing, 0, 1, true, "m"),
      fin("knuckle_height_m", &FingerModel::knuckle_height, 0, 1, false, "m"),
      fin("knuckle_width_m", &FingerModel::knuckle_width, 0, 1, true, "m"),
      fin("proximal_length_m", &FingerModel::proximal_length, 0, 1, true, "m"),
      fin("distal_length_m", &FingerModel::distal_length, 0, 1, true, "m"),
      fin("link_width_m", &FingerModel::link_width, 0, 1, true, "m"),
      fin("proximal_thickness_m", &FingerModel::proximal_thickness, 0, 1, false, "m"),
      fin("distal_thickness_m", &FingerModel::distal_thickness, 0, 1, false, "m"),
      fin("open_proximal_rad", &FingerModel::open_proximal, -kPi, kPi, false, "rad"),
      fin("open_distal_rad", &FingerModel::open_distal, -kPi, kPi, false, "rad"),
      ten("proximal_pulley_radius_m", &TendonModel::proximal_pulley_radius, 0, 1, true, "m"),
      ten("distal_pulley_radius_m", &TendonModel::distal_pulley_radius, 0, 1, true, "m"),
      ten("proximal_stiffness_nm_per_rad", &TendonModel::proximal_stiffness, 0, 100, true, "N m/rad"),
      ten("distal_stiffness_nm_per_rad", &TendonModel::distal_stiffness, 0, 100, true, "N m/rad"),
      ten("proximal_preload_nm", &TendonModel::proximal_preload, 0, 10, false, "N m"),
      ten("distal_preload_nm", &TendonModel::distal_preload, 0, 10, false, "N m"),
      ten("spool_radius_m", &TendonModel::spool_radius, 0, 1, true, "m"),
  };
  return f;
}

Real& member(GripperModel& g, const Field& f) {
  if (f.top != nullptr) return g.*(f.top);
  if (f.finger != nullptr) return g.finger.*(f.finger);
  return g.tendon.*(f.tendon);
}

std::string name_of(const Field& f) {
  return std::string(f.group).empty() ? std::string(f.key) : std::string(f.group) + "." + f.key;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

[[noreturn]] void fail(const std::string& file, const std::string& field, const std::string& why) {
  throw LoadError(file, "field " + field + ": " + why);
}

double number(const nlohmann::json& v, const std::string& file, const std::string& field) {
  if (!v.is_number()) fail(file, field, std::string("expected a number, got ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(file, field, "not finite");
  return d;
}

void check_keys(const nlohmann::json& obj, const std::string& file, const std::string& where,
                const std::vector<std::string>& allowed) {
  if (!obj.is_object()) fail(file, where.empty() ? "(top level)" : where, std::string("expected an object, got ") + obj.type_name());
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || a == it.key();
    if (!ok) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(file, where.empty() ? it.key() : where + "." + it.key(), "unknown key (known: " + list + ")");
    }
  }
}

}  // namespace

nlohmann::ordered_json gripper_to_json(const GripperModel& g0, bool with_schema) {
  GripperModel g = g0;
  nlohmann::ordered_json j, finger, tendon;
  if (with_schema) j["schema"] = kGripperSchema;
  for (const Field& f : fields()) {
    const double v = member(g, f);
    if (std::string(f.group).empty()) {
      j[f.key] = v;
    } else if (std::string(f.group) == "finger") {
      finger[f.key] = v;
      if (std::string(f.key) == "distal_thickness_m") {  // the limits after the links, as before
        finger["proximal_limits_rad"] = {g.finger.proximal_limits.lo, g.finger.proximal_limits.hi};
        finger["distal_limits_rad"] = {g.finger.distal_limits.lo, g.finger.distal_limits.hi};
      }
    } else {
      tendon[f.key] = v;
    }
  }
  j["finger"] = finger;
  j["tendon"] = tendon;
  return j;
}

GripperModel gripper_from_json(const nlohmann::json& j, const std::string& file) {
  GripperModel g = default_gripper();
  std::vector<std::string> top_keys = {"schema", "finger", "tendon"}, finger_keys, tendon_keys;
  for (const Field& f : fields()) {
    const std::string grp = f.group;
    (grp.empty() ? top_keys : grp == "finger" ? finger_keys : tendon_keys).push_back(f.key);
  }
  finger_keys.push_back("proximal_limits_rad");
  finger_keys.push_back("distal_limits_rad");
  check_keys(j, file, "", top_keys);
  if (j.contains("schema") && j["schema"] != kGripperSchema) {
    fail(file, "schema", std::string("expected \"") + kGripperSchema + "\", got " + j["schema"].dump());
  }
  if (j.contains("finger")) check_keys(j["finger"], file, "finger", finger_keys);
  if (j.contains("tendon")) check_keys(j["tendon"], file, "tendon", tendon_keys);
  for (const Field& f : fields()) {
    const std::string grp = f.group;
    const nlohmann::json* src = grp.empty() ? &j : (j.contains(grp) ? &j[grp] : nullptr);
    if (src == nullptr || !src->contains(f.key)) continue;
    const std::string name = name_of(f);
    const double v = number((*src)[f.key], file, name);
    if ((f.lo_open ? !(v > f.lo) : !(v >= f.lo)) || v > f.hi) {
      fail(file, name, num(v) + " " + f.unit + " is outside " + (f.lo_open ? "(" : "[") + num(f.lo) +
                           ", " + num(f.hi) + "] " + f.unit);
    }
    member(g, f) = static_cast<Real>(v);
  }
  if (j.contains("finger")) {
    for (const char* key : {"proximal_limits_rad", "distal_limits_rad"}) {
      if (!j["finger"].contains(key)) continue;
      const std::string name = std::string("finger.") + key;
      const nlohmann::json& a = j["finger"][key];
      if (!a.is_array() || a.size() != 2) fail(file, name, "expected [lo, hi] (two numbers, rad)");
      const double lo = number(a[0], file, name + "[0]"), hi = number(a[1], file, name + "[1]");
      if (lo < -kPi || hi > kPi) fail(file, name, "limits must lie within [-pi, pi] rad");
      if (!(lo <= hi)) fail(file, name, "lo " + num(lo) + " > hi " + num(hi));
      JointLimits& L = std::string(key) == "proximal_limits_rad" ? g.finger.proximal_limits : g.finger.distal_limits;
      L.lo = static_cast<Real>(lo);
      L.hi = static_cast<Real>(hi);
    }
  }
  const char* why = nullptr;
  if (!ok(g.validate(&why))) {
    // validate() names the core's field; the file's keys carry a unit suffix.
    throw LoadError(file, std::string("the gripper is not valid: ") + (why != nullptr ? why : "?") +
                              " (keys of the file carry unit suffixes, e.g. palm_width_m)");
  }
  return g;
}

GripperModel load_gripper(const std::string& path) {
  check_readable(path, "gripper file");
  std::ifstream in(path, std::ios::binary);
  nlohmann::json j;
  // A key given twice in one object: JSON leaves it open, nlohmann keeps the
  // last one, so {"palm_width_m": -1, "palm_width_m": 0.1} would pass without
  // a word. The parser's callback sees every key and refuses a repeat.
  std::vector<std::set<std::string>> keys;
  const nlohmann::json::parser_callback_t once = [&](int, nlohmann::json::parse_event_t ev, nlohmann::json& v) {
    using E = nlohmann::json::parse_event_t;
    if (ev == E::object_start) keys.emplace_back();
    if (ev == E::object_end && !keys.empty()) keys.pop_back();
    if (ev == E::key && !keys.empty() && !keys.back().insert(v.get<std::string>()).second)
      throw LoadError(path, "key \"" + v.get<std::string>() + "\" appears twice in one object");
    return true;
  };
  try {
    j = nlohmann::json::parse(in, once);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e400
    std::string what = e.what();
    const std::size_t at = what.find("] ");
    throw LoadError(path, "not valid JSON: " + (at == std::string::npos ? what : what.substr(at + 2)));
  }
  return gripper_from_json(j, path);
}

}  // namespace hostio
}  // namespace slicegrasp
