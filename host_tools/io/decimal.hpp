// io/decimal.hpp — one number of a text file, read as the file readers read it.
//
// parse_decimal(t, &v): true when all of t is a decimal floating-point number
// as strtod reads it ("1", "-0.5", "+.5", "1e-3", and "nan", "inf", 1e400 as
// inf: the caller checks finiteness and names it; errno is ERANGE after an
// underflow). Leading white space and hexadecimal ("0x1p3", "-0X1"), which
// strtod also reads, are refused: no point-cloud or mesh writer emits them,
// so they mean a damaged or foreign file, and on the command line a typo. Uses the C locale's
// decimal point (the tools never call setlocale). Host code; header only;
// thread-safe.
#pragma once
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string>

namespace slicegrasp {
namespace hostio {

inline bool parse_decimal(const std::string& t, double* v) {
  if (t.empty() || std::isspace(static_cast<unsigned char>(t[0])) != 0) return false;
  const std::size_t sign = (t[0] == '+' || t[0] == '-') ? 1 : 0;
  if (t.size() > sign + 1 && t[sign] == '0' && (t[sign + 1] == 'x' || t[sign + 1] == 'X')) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

}  // namespace hostio
}  // namespace slicegrasp
