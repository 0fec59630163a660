// io/ascii_case.hpp — ASCII lower-casing for keywords and file extensions.
//
// ascii_lower(s): s with 'A'-'Z' mapped to 'a'-'z' and every other byte kept,
// whatever the C locale says (bytes from 0x80 on, UTF-8, are never changed).
// lower_extension(path): the extension of `path` with its dot, lower-cased
// (".PLY" -> ".ply"), or "" when the file name has none ("mesh", ".hidden").
// Host code; header only; thread-safe.
#pragma once
#include <filesystem>
#include <string>

namespace slicegrasp {
namespace hostio {

inline std::string ascii_lower(std::string s) {
  for (char& ch : s) {
    if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
  }
  return s;
}

inline std::string lower_extension(const std::string& path) {
  return ascii_lower(std::filesystem::path(path).extension().string());
}

}  // namespace hostio
}  // namespace slicegrasp
