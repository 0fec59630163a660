// host_tools/xml_text.hpp — text for SVG and HTML written by the host tools.
#pragma once

#include <string>

namespace slicegrasp {

/// `s` with <, >, & and " replaced by their XML entities (for element text and
/// double-quoted attribute values).
inline std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

}  // namespace slicegrasp
