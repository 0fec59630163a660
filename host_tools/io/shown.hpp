// io/shown.hpp — a token of the user's input as an error message shows it.
//
// shown_token(t): t itself when it has at most 40 characters, else its first
// 40 and its length ("abc...xyz... (10000000 characters)"), so a 10 MB word
// in a file or on the command line makes a short message, not a 10 MB one.
// Host code; header only (the log tools include it too); thread-safe.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace slicegrasp {
namespace hostio {

inline constexpr std::size_t kShownTokenChars = 40;

inline std::string shown_token(std::string_view token) {
  if (token.size() <= kShownTokenChars) return std::string(token);
  return std::string(token.substr(0, kShownTokenChars)) + "... (" + std::to_string(token.size()) + " characters)";
}

}  // namespace hostio
}  // namespace slicegrasp
