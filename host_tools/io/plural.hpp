// io/plural.hpp — a count and its noun, for notes and summaries.
//
// count_text(1, "edge", "edges") is "1 edge"; count_text(2, ...) "2 edges";
// count_text(0, ...) "0 edges". Host code; header only; thread-safe.
#pragma once
#include <cstddef>
#include <string>

namespace slicegrasp {
namespace hostio {

inline std::string count_text(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace hostio
}  // namespace slicegrasp
