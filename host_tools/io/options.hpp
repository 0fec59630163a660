// io/options.hpp — the checks of numeric option values, one message style for
// every command (plan, report, scan, log, ctl, slicegrasp-mock,
// slicegrasp-gripper), and the interface-name check of the CAN tools.
//
// CLI11 validators, so a bad value exits 2 at parsing, before any file or
// socket is opened. CLI11's own Range lets NaN through and prints its bounds
// as "1.000000 to 169.000000" (DBL_MAX in 300 digits); these name the option's
// meaning and the range, and show the user's token cut by shown_token():
//   --mu: 'abc' is not a finite number (friction coefficient)
//   --spacing: 1e308 is outside (0, 1e+06] (up-sampling spacing, metres)
//   --seed: '-1' is not a whole number from 0 to 18446744073709551615 (noise seed)
// Host code; header-only (the command-line targets link CLI11).
#pragma once
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

#include "io/decimal.hpp"
#include "io/shown.hpp"

namespace slicegrasp {
namespace hostio {

/// A finite decimal number (the whole token, no leading white space, no
/// hexadecimal) in [lo, hi], or (lo, hi] when `lo_open`; hi = +inf for no
/// upper bound.
/// `what` says what the value is, e.g. "friction coefficient".
inline CLI::Validator number_in(double lo, double hi, bool lo_open, const std::string& what) {
  char range[80];
  if (std::isinf(hi)) std::snprintf(range, sizeof range, "%s%g, inf)", lo_open ? "(" : "[", lo);
  else std::snprintf(range, sizeof range, "%s%g, %g]", lo_open ? "(" : "[", lo, hi);
  const std::string desc = range;
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        double d = 0;
        if (!parse_decimal(v, &d) || !std::isfinite(d))
          return "'" + shown_token(v) + "' is not a finite number (" + what + ")";
        if (errno == ERANGE) return "'" + shown_token(v) + "' is too small for a double, it underflows (" + what + ")";
        if ((lo_open ? !(d > lo) : !(d >= lo)) || !(d <= hi)) return shown_token(v) + " is outside " + desc + " (" + what + ")";
        return std::string();
      },
      desc, "");
}

/// A whole number in [lo, hi]: decimal digits only (no sign, white space or
/// fraction: '-1' read into an unsigned option would wrap round to 2^64 - 1).
/// The token is rewritten without leading zeros: CLI11 converts integers in
/// base 0, so '010' would have become 8 and '08' an error naming no range.
/// It rewrites, so add it with ->transform(), not ->check() (which hands a
/// validator a copy).
inline CLI::Validator whole_in(unsigned long long lo, unsigned long long hi, const std::string& what) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        const unsigned long long n = v.empty() || v[0] < '0' || v[0] > '9' ? 0 : std::strtoull(v.c_str(), &end, 10);
        if (end != v.c_str() + v.size() || errno == ERANGE || n < lo || n > hi)
          return "'" + shown_token(v) + "' is not a whole number from " + std::to_string(lo) + " to " +
                 std::to_string(hi) + " (" + what + ")";
        v = std::to_string(n);
        return std::string();
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", "");
}

/// Pixels "WxH", each a whole number in 1..max_side (decimal digits), rewritten
/// as plain "WxH" (add it with ->transform()).
inline CLI::Validator resolution_in(unsigned max_side, const std::string& what) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        const std::size_t x = v.find('x');
        const auto side = [&](const std::string& t) {
          if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return 0ul;
          return std::stoul(t);
        };
        const unsigned long w = x == std::string::npos ? 0 : side(v.substr(0, x));
        const unsigned long h = x == std::string::npos ? 0 : side(v.substr(x + 1));
        if (w < 1 || h < 1 || w > max_side || h > max_side)
          return "'" + shown_token(v) + "' is not WxH with each side a whole number from 1 to " +
                 std::to_string(max_side) + " (" + what + ")";
        v = std::to_string(w) + "x" + std::to_string(h);
        return std::string();
      },
      "WxH", "");
}

/// Longest Linux interface name: IFNAMSIZ - 1 bytes.
inline constexpr std::size_t kMaxInterfaceName = 15;

/// A Linux interface name as the kernel's dev_valid_name() takes it: 1 to 15
/// bytes, no white space, '/' or ':', not "." or ".." (other bytes, UTF-8
/// too, are allowed). Checked at parsing, so a bad name exits 2 before any
/// socket is opened.
inline CLI::Validator iface_name() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        const std::string shown = "'" + shown_token(v) + "'";
        if (v.empty() || v.size() > kMaxInterfaceName)
          return "interface name " + shown + " must have 1 to 15 characters (IFNAMSIZ)";
        if (v == "." || v == "..") return "interface name " + shown + " is not a valid name";
        for (const char ch : v) {
          if (std::isspace(static_cast<unsigned char>(ch)) != 0 || ch == '/' || ch == ':')
            return "interface name " + shown + " may not hold white space, '/' or ':'";
        }
        return std::string();
      },
      "NAME", "");
}

}  // namespace hostio
}  // namespace slicegrasp
