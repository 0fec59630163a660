// canlog/candump_line.cpp — candump -l line formatter and strict parser.
#include "candump_line.hpp"

#include <cinttypes>
#include <cstdio>

namespace slicegrasp {
namespace canlog {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

char* put_hex(char* p, std::uint32_t v, int digits) noexcept {
  for (int i = digits - 1; i >= 0; --i) *p++ = kHex[(v >> (4 * i)) & 0xFu];
  return p;
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool fail(ParseError* err, std::size_t col, std::string msg) {
  if (err != nullptr) {
    err->column = col + 1;
    err->message = std::move(msg);
  }
  return false;
}

std::string shown(char c) {
  if (c >= 0x20 && c < 0x7F) return std::string("'") + c + "'";
  char b[16];
  std::snprintf(b, sizeof b, "byte 0x%02X", static_cast<unsigned>(static_cast<unsigned char>(c)));
  return b;
}

// At '_' (s[*i]) after a classic frame of f->len bytes: the raw DLC digit 9..F
// (can-utils' CC_DLC_DELIM). Advances *i past it.
bool parse_raw_dlc(std::string_view s, std::size_t* i, LogFrame* f, ParseError* err) {
  if (f->is_error()) return fail(err, *i, "frame: an error frame has no raw DLC ('_')");
  if (f->len != 8)
    return fail(err, *i, "raw DLC '_': only a frame of 8 data bytes has one (this has " + std::to_string(f->len) + ")");
  const int d = *i + 1 < s.size() ? hex_value(s[*i + 1]) : -1;
  if (d < 9) return fail(err, *i + 1, "raw DLC: expected one hex digit 9..F after '_'");
  f->len8_dlc = static_cast<std::uint8_t>(d);
  *i += 2;
  return true;
}

}  // namespace

bool has_raw_dlc(const LogFrame& f) noexcept {
  return !f.fd && !f.is_error() && f.len == 8 && f.len8_dlc >= 9 && f.len8_dlc <= 15;
}

bool valid_fd_length(std::size_t len) noexcept {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

std::size_t format_line(const LogFrame& f, char* out) noexcept {
  int n = std::snprintf(out, kMaxLineChars, "(%010" PRId64 ".%06" PRId32 ") ", f.sec, f.usec);
  char* p = out + n;
  const std::size_t il = f.iface.size() > kMaxIfaceLen ? kMaxIfaceLen : f.iface.size();
  for (std::size_t i = 0; i < il; ++i) *p++ = f.iface[i];
  *p++ = ' ';
  if (f.is_error()) {
    p = put_hex(p, f.can_id & (kEffMask | kErrFlag), 8);
  } else if (f.is_extended()) {
    p = put_hex(p, f.can_id & kEffMask, 8);
  } else {
    p = put_hex(p, f.can_id & kSffMask, 3);
  }
  *p++ = '#';
  std::size_t len = f.len;
  if (f.fd) {
    *p++ = '#';
    *p++ = kHex[f.fd_flags & 0xFu];
    if (len > 64) len = 64;
  } else if (f.is_rtr() && !f.is_error()) {
    *p++ = 'R';
    if (f.len > 0 && f.len <= 8) *p++ = kHex[f.len];
    len = 0;
  } else if (len > 8) {
    len = 8;
  }
  for (std::size_t i = 0; i < len; ++i) {
    *p++ = kHex[f.data[i] >> 4];
    *p++ = kHex[f.data[i] & 0xFu];
  }
  if (has_raw_dlc(f)) {
    *p++ = '_';
    *p++ = kHex[f.len8_dlc];
  }
  if (f.direction == 'R' || f.direction == 'T') {
    *p++ = ' ';
    *p++ = f.direction;
  }
  *p++ = '\n';
  *p = '\0';
  return static_cast<std::size_t>(p - out);
}

std::string format_line(const LogFrame& f) {
  char buf[kMaxLineChars];
  const std::size_t n = format_line(f, buf);
  return std::string(buf, n);
}

bool parse_line(std::string_view s, LogFrame* out, ParseError* err) {
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  LogFrame f;
  std::size_t i = 0;
  if (s.empty()) return fail(err, 0, "empty line (expected '(seconds.microseconds) interface frame')");
  if (s[0] != '(') return fail(err, 0, "expected '(' starting the timestamp, found " + shown(s[0]));
  // candump -x ends the line with " R" (received) or " T" (sent by this host).
  if (s.size() >= 2 && s[s.size() - 2] == ' ' && (s.back() == 'R' || s.back() == 'T')) {
    f.direction = s.back();
    s.remove_suffix(2);
  }
  i = 1;
  const std::size_t sec_start = i;
  std::int64_t sec = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
    if (i - sec_start >= kMaxSecondsDigits)
      return fail(err, i, "timestamp seconds too long (more than 12 digits: past the year 33658)");
    sec = sec * 10 + (s[i] - '0');
    ++i;
  }
  if (i == sec_start) return fail(err, i, "timestamp: expected seconds digits");
  if (i >= s.size() || s[i] != '.')
    return fail(err, i, "timestamp: expected '.' after the seconds");
  ++i;
  const std::size_t us_start = i;
  std::int32_t usec = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9' && i - us_start < 6) {
    usec = usec * 10 + (s[i] - '0');
    ++i;
  }
  if (i - us_start != 6) return fail(err, i, "timestamp: expected exactly 6 digits of microseconds");
  if (i >= s.size() || s[i] != ')') return fail(err, i, "timestamp: expected ')' after 6 digits of microseconds");
  ++i;
  if (i >= s.size() || s[i] != ' ') return fail(err, i, "expected a space after the timestamp");
  // candump right-aligns the names when it records several interfaces (%*s):
  // the spaces before a shorter name are padding.
  while (i < s.size() && s[i] == ' ') ++i;
  const std::size_t if_start = i;
  while (i < s.size() && s[i] != ' ' && s[i] != '\t') {
    if (static_cast<unsigned char>(s[i]) < 0x21 || static_cast<unsigned char>(s[i]) > 0x7E)
      return fail(err, i, "interface name: unexpected " + shown(s[i]));
    ++i;
  }
  if (i == if_start) return fail(err, i, "expected an interface name after the timestamp");
  if (i - if_start > kMaxIfaceLen)
    return fail(err, if_start, "interface name longer than 15 characters");
  f.iface.assign(s.substr(if_start, i - if_start));
  if (i >= s.size() || s[i] != ' ') return fail(err, i, "expected one space and a frame after the interface name");
  ++i;
  const std::size_t id_start = i;
  std::uint32_t v = 0;
  while (i < s.size() && hex_value(s[i]) >= 0 && i - id_start < 9) {
    v = (v << 4) | static_cast<std::uint32_t>(hex_value(s[i]));
    ++i;
  }
  const std::size_t id_digits = i - id_start;
  if (i >= s.size() || s[i] != '#') {
    if (id_digits == 0) return fail(err, i, "frame: expected a hex identifier");
    return fail(err, i, "frame: expected '#' after the identifier");
  }
  if (id_digits == 3) {
    if (v > kSffMask) return fail(err, id_start, "frame: standard identifier above 7FF");
    f.can_id = v;
  } else if (id_digits == 8) {
    if (v & kErrFlag) {
      if (v & (kEffFlag | kRtrFlag)) return fail(err, id_start, "frame: error frame identifier with EFF/RTR bits");
      f.can_id = v;
    } else if (v > kEffMask) {
      return fail(err, id_start, "frame: extended identifier above 1FFFFFFF");
    } else {
      f.can_id = v | kEffFlag;
    }
  } else {
    return fail(err, id_start, "frame: identifier must have 3 (standard) or 8 (extended) hex digits, found " +
                                   std::to_string(id_digits));
  }
  ++i;  // '#'
  std::size_t max_len = 8;
  if (i < s.size() && s[i] == '#') {
    if (f.is_error()) return fail(err, i, "frame: an error frame cannot be CAN FD");
    ++i;
    if (i >= s.size() || hex_value(s[i]) < 0) return fail(err, i, "CAN FD frame: expected one hex digit of flags after '##'");
    f.fd = true;
    f.fd_flags = static_cast<std::uint8_t>(hex_value(s[i]));
    ++i;
    max_len = 64;
  } else if (i < s.size() && (s[i] == 'R' || s[i] == 'r')) {
    if (f.is_error()) return fail(err, i, "frame: an error frame cannot be a remote frame");
    ++i;
    f.can_id |= kRtrFlag;
    if (i < s.size()) {
      const int d = hex_value(s[i]);
      if (d < 0 || d > 8) return fail(err, i, "remote frame: expected a DLC digit 0..8 or the end of the line after 'R'");
      f.len = static_cast<std::uint8_t>(d);
      ++i;
    }
    if (i < s.size() && s[i] == '_' && !parse_raw_dlc(s, &i, &f, err)) return false;
    if (i != s.size()) return fail(err, i, "remote frame: unexpected " + shown(s[i]) + " after the DLC");
    *out = std::move(f);
    out->sec = sec;
    out->usec = usec;
    return true;
  }
  std::size_t n = 0;
  while (i < s.size()) {
    if (s[i] == '_' && !f.fd) {
      f.len = static_cast<std::uint8_t>(n);
      if (!parse_raw_dlc(s, &i, &f, err)) return false;
      if (i != s.size()) return fail(err, i, "data: unexpected " + shown(s[i]) + " after the raw DLC");
      break;
    }
    const int hi = hex_value(s[i]);
    if (hi < 0) return fail(err, i, "data: expected a hex digit, found " + shown(s[i]));
    if (i + 1 >= s.size()) return fail(err, i + 1, "data: odd number of hex digits (half a byte)");
    const int lo = hex_value(s[i + 1]);
    if (lo < 0) return fail(err, i + 1, "data: expected a hex digit, found " + shown(s[i + 1]));
    if (n >= max_len)
      return fail(err, i, std::string("data: more than ") + std::to_string(max_len) + " bytes" +
                              (f.fd ? "" : " in a classic frame"));
    f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
    i += 2;
  }
  if (f.fd && !valid_fd_length(n))
    return fail(err, i, "CAN FD frame: " + std::to_string(n) + " data bytes is not a CAN FD length");
  f.len = static_cast<std::uint8_t>(n);
  f.sec = sec;
  f.usec = usec;
  *out = std::move(f);
  return true;
}

}  // namespace canlog
}  // namespace slicegrasp
