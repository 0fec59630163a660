// firmware/onboard_plan/text.hpp — text into a fixed buffer, without printf.
//
// Why it exists: newlib's printf family allocates (its stdio buffers and
// dtoa use malloc), and an image meant to prove "no heap" cannot link it. The
// on-board report is built here instead; the host reference uses the same
// code, so both sides print the same digits for the same numbers.
//
// Never writes past the buffer: text that does not fit is dropped and
// truncated() turns true; the buffer always holds a NUL-terminated string.
#pragma once

#include <cstddef>
#include <cstdint>

#include "slicegrasp/types.hpp"

namespace onboard {

class TextBuffer {
 public:
  /// `buf` holds `cap` >= 1 chars and must outlive the TextBuffer.
  TextBuffer(char* buf, std::size_t cap) noexcept : buf_(buf), cap_(cap) { buf_[0] = '\0'; }

  TextBuffer& text(const char* s) noexcept;
  TextBuffer& integer(std::int64_t v) noexcept;
  TextBuffer& uinteger(std::uint64_t v) noexcept;
  /// `v` with `decimals` (0..9) digits after the point, rounded half away from
  /// zero; "nan", "inf", "-inf" for those, and "overflow" when |v| >= 4e9.
  TextBuffer& fixed(slicegrasp::Real v, int decimals) noexcept;
  /// "key=" (a line of the key=value report starts so).
  TextBuffer& key(const char* k) noexcept { return text(k).text("="); }

  const char* c_str() const noexcept { return buf_; }
  std::size_t size() const noexcept { return len_; }
  bool truncated() const noexcept { return truncated_; }

 private:
  void put(char c) noexcept;
  char* buf_;
  std::size_t cap_;
  std::size_t len_ = 0;
  bool truncated_ = false;
};

}  // namespace onboard
