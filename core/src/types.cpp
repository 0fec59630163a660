// types.cpp — names of statuses and validation of views.
#include "slicegrasp/types.hpp"

namespace slicegrasp {

const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kEmptyInput: return "empty input";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kDegenerate: return "degenerate input";
    case Status::kNotFound: return "not found";
  }
  return "unknown status";
}

Status PointSet::validate() const noexcept {
  if (stride < 3) return Status::kInvalidArgument;
  if (count > 0 && xyz == nullptr) return Status::kInvalidArgument;
  return Status::kOk;
}

}  // namespace slicegrasp
