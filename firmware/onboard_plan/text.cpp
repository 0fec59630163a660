// text.cpp — the fixed-buffer formatter (see text.hpp).
#include "text.hpp"

#include <cmath>

namespace onboard {

void TextBuffer::put(char c) noexcept {
  if (len_ + 1 >= cap_) {
    truncated_ = true;
    return;
  }
  buf_[len_++] = c;
  buf_[len_] = '\0';
}

TextBuffer& TextBuffer::text(const char* s) noexcept {
  while (*s != '\0') put(*s++);
  return *this;
}

TextBuffer& TextBuffer::uinteger(std::uint64_t v) noexcept {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  while (n > 0) put(digits[--n]);
  return *this;
}

TextBuffer& TextBuffer::integer(std::int64_t v) noexcept {
  if (v < 0) {
    put('-');
    // -(v + 1) + 1 stays in range for the most negative value.
    return uinteger(static_cast<std::uint64_t>(-(v + 1)) + 1u);
  }
  return uinteger(static_cast<std::uint64_t>(v));
}

TextBuffer& TextBuffer::fixed(slicegrasp::Real v, int decimals) noexcept {
  using slicegrasp::Real;
  if (std::isnan(v)) return text("nan");
  if (std::isinf(v)) return text(v < 0 ? "-inf" : "inf");
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  const bool negative = v < 0;
  Real a = negative ? -v : v;
  // 32-bit conversions only: a float-to-64-bit conversion is a libgcc routine
  // that computes in double, which a single-precision build must not link.
  if (a >= Real(4e9)) return text("overflow");
  std::uint32_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10u;
  const Real whole_r = std::floor(a);
  std::uint64_t whole = static_cast<std::uint32_t>(whole_r);
  std::uint32_t frac = static_cast<std::uint32_t>(std::floor((a - whole_r) * static_cast<Real>(scale) + Real(0.5)));
  if (frac >= scale) {  // rounding carried into the whole part
    frac -= scale;
    ++whole;
  }
  if (negative && (whole != 0 || frac != 0)) put('-');
  uinteger(whole);
  if (decimals > 0) {
    put('.');
    for (std::uint32_t d = scale / 10u; d > 0; d /= 10u) put(static_cast<char>('0' + (frac / d) % 10u));
  }
  return *this;
}

}  // namespace onboard
