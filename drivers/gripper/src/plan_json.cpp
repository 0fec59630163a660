// plan_json.cpp — reads a grasp out of the planner's JSON (see plan_json.hpp).
#include "slicegrasp/gripper/plan_json.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace slicegrasp {
namespace gripper {

PlannedGrasp load_planned_grasp(const std::string& path, int rank) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
    if (j.at("schema").get<std::string>() != "slicegrasp.plan/1")
      throw std::runtime_error("schema is not slicegrasp.plan/1");
    const auto& grasps = j.at("grasps");
    if (rank < 1 || static_cast<std::size_t>(rank) > grasps.size())
      throw std::runtime_error("no grasp of rank " + std::to_string(rank) + " (file has " +
                               std::to_string(grasps.size()) + ")");
    const auto& g = grasps.at(static_cast<std::size_t>(rank - 1));
    PlannedGrasp p;
    p.object_file = j.at("file").get<std::string>();
    p.scale = j.at("scale").get<double>();
    if (!(p.scale > 0) || !std::isfinite(p.scale)) throw std::runtime_error("scale must be finite and > 0");
    p.rank = rank;
    p.found = g.at("found").get<bool>();
    const auto& R = g.at("pose").at("R");
    const auto& t = g.at("pose").at("t");
    if (R.size() != 9 || t.size() != 3) throw std::runtime_error("pose must have R[9] and t[3]");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) p.pose.R(r, c) = static_cast<Real>(R.at(static_cast<std::size_t>(3 * r + c)).get<double>());
      p.pose.t(r) = static_cast<Real>(t.at(static_cast<std::size_t>(r)).get<double>());
    }
    // a damaged R would place the object in a distorted frame, and the mock's
    // fingers would stop at angles no plan gave
    if (!is_rotation(p.pose.R)) {
      throw std::runtime_error("grasp " + std::to_string(rank) + ": pose R is not a rotation (R^T R = I within 1e-4, det > 0)");
    }
    if (!p.pose.t.allFinite()) throw std::runtime_error("grasp " + std::to_string(rank) + ": pose t is not finite");
    for (std::size_t f = 0; f < 2; ++f)
      for (std::size_t k = 0; k < 2; ++k) {
        p.theta[f][k] = g.at("joints_rad").at(f).at(k).get<double>();
        p.stops[f][k] = g.at("stops").at(f).at(k).get<std::string>();
        if (!std::isfinite(p.theta[f][k])) {
          throw std::runtime_error("grasp " + std::to_string(rank) + ": joints_rad is not finite");
        }
      }
    const auto rf = g.find("refined");
    if (rf != g.end() && rf->is_object() && rf->at("outcome").get<std::string>() == "both fingers") {
      p.has_refined = true;
      for (std::size_t f = 0; f < 2; ++f) {
        for (std::size_t k = 0; k < 2; ++k) {
          p.refined_theta[f][k] = rf->at("joints_rad").at(f).at(k).get<double>();
          if (!std::isfinite(p.refined_theta[f][k])) {
            throw std::runtime_error("grasp " + std::to_string(rank) + ": refined joints_rad is not finite");
          }
        }
        const auto& tendon = rf->at("tendon");
        p.refined_tendon_m[f] = tendon.is_null() ? 0.0 : tendon.at("displacement_m").at(f).get<double>();
      }
    }
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind(path + ":", 0) == 0) throw;
    throw std::runtime_error(path + ": " + what);
  }
}

}  // namespace gripper
}  // namespace slicegrasp
