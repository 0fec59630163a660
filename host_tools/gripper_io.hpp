// host_tools/gripper_io.hpp — the gripper description file (JSON) of the
// command line: `slicegrasp gripper --print-default`, `plan --gripper FILE`.
//
// Why it exists: users plan for their own gripper's dimensions, joint limits
// and tendon; the core takes a GripperModel (slicegrasp/gripper.hpp), and this
// maps it to and from a documented JSON object (docs/gripper.md), the same
// object the plan JSON carries under "gripper".
//
// Units are in every key's suffix: _m metres, _rad radians, _nm newton-metres,
// _nm_per_rad newton-metres per radian. Frames: the gripper frame G of
// gripper.hpp (z approach, x across the fingers).
//
// Reading: every key is optional (a missing one keeps the built-in default,
// default_gripper()); an unknown key, a value of the wrong type, a value
// outside its field's range (the range is named) or a combination that
// GripperModel::validate() refuses is an error, thrown as hostio::LoadError
// "FILE: field NAME: problem". Malformed JSON names the line and column.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "slicegrasp/gripper.hpp"

namespace slicegrasp {
namespace hostio {

/// Schema name written as "schema" by gripper_to_json (and accepted, optional, on reading).
constexpr const char* kGripperSchema = "slicegrasp.gripper/1";

/// The gripper as JSON: palm_width_m, palm_depth_m, palm_thickness_m,
/// finger_spacing_m, finger {...}, tendon {...} (docs/gripper.md). With
/// `with_schema`, a leading "schema" key.
nlohmann::ordered_json gripper_to_json(const GripperModel& g, bool with_schema = false);

/// Reads a gripper from `j` (see above); `file` names the source in errors.
GripperModel gripper_from_json(const nlohmann::json& j, const std::string& file);

/// Reads and parses the file `path`. Throws hostio::LoadError.
GripperModel load_gripper(const std::string& path);

}  // namespace hostio
}  // namespace slicegrasp
