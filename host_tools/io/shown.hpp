// io/shown.hpp — a token of the user's input as an error message shows it.
//
// shown_token(t): t itself when it has at most 40 characters, else its first
// 40 and its length ("abc...xyz... (10000000 characters)"), so a 10 MB word
// in a file or on the command line makes a short message, not a 10 MB one.
// Control bytes (below 0x20, and 0x7f) are shown as \xNN: a NUL would end
// the message where it is printed as a C string, and an escape sequence
// would act on the user's terminal. Bytes from 0x80 on (UTF-8) are kept.
// Host code; header only (the log tools include it too); thread-safe.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace slicegrasp {
namespace hostio {

inline constexpr std::size_t kShownTokenChars = 40;

inline std::string shown_token(std::string_view token) {
  std::string out;
  const std::string_view shown = token.substr(0, kShownTokenChars);
  for (const char ch : shown) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    } else {
      out.push_back(ch);
    }
  }
  if (token.size() > kShownTokenChars) out += "... (" + std::to_string(token.size()) + " characters)";
  return out;
}

}  // namespace hostio
}  // namespace slicegrasp
