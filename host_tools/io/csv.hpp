// io/csv.hpp — one CSV field, quoted as RFC 4180 says.
//
// Why it exists: `slicegrasp report --csv` and the CAN log's decoded CSV
// write free text (file names, class names, error messages, interface names)
// into CSV cells; one quoting rule serves both.
#pragma once
#include <string>

namespace slicegrasp {
namespace hostio {

/// `s` unchanged when it holds no ',', '"', CR or LF; else in double quotes
/// with every '"' doubled.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace hostio
}  // namespace slicegrasp
