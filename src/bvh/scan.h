// Internal to src/bvh: character classes and the number scanner shared by the parser and writer.
#pragma once

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <system_error>

namespace mwarp::bvh::internal {

// Whitespace inside a line. '\n' ends a line and is not in this class; a '\r' anywhere in a line
// (the CR of CRLF, or a stray one) separates tokens like a space.
inline bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
inline bool IsDigit(char c) { return c >= '0' && c <= '9'; }

enum class NumberStatus : std::uint8_t {
  kOk,
  kNotNumber,   // no number at all at the start of the token
  kOutOfRange,  // overflow (1e999) or underflow to zero (1e-400)
  kNotFinite,   // "nan", "inf", "infinity"
};

struct NumberResult {
  const char* end;  // one past the last character of the number (valid when status == kOk)
  NumberStatus status;
};

// Parses the decimal number that starts at `p` (the grammar of strtod without hex: optional sign,
// '+' included, digits with an optional '.', at least one digit, optional exponent). Does not check
// what follows the number. The result is the correctly rounded double, identical to
// std::from_chars: simple decimals (<= 19 digits, |power of ten| <= 22, mantissa <= 2^53) take an
// exact fast path (one IEEE multiplication or division of two exactly representable doubles is
// correctly rounded, Clinger 1990); everything else goes to std::from_chars.
inline NumberResult ParseNumber(const char* p, const char* end, double* out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* s = p;
  bool negative = false;
  if (s < end && (*s == '-' || *s == '+')) {
    negative = *s == '-';
    ++s;
  }
  std::uint64_t mantissa = 0;
  int digits = 0;
  int fraction_digits = 0;
  while (s < end && IsDigit(*s)) {
    mantissa = mantissa * 10 + static_cast<std::uint64_t>(*s - '0');
    ++digits;
    ++s;
  }
  if (s < end && *s == '.') {
    ++s;
    while (s < end && IsDigit(*s)) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(*s - '0');
      ++digits;
      ++fraction_digits;
      ++s;
    }
  }
  if (digits > 0) {
    int exponent = 0;
    if (s < end && (*s == 'e' || *s == 'E')) {
      const char* t = s + 1;
      bool exponent_negative = false;
      if (t < end && (*t == '+' || *t == '-')) {
        exponent_negative = *t == '-';
        ++t;
      }
      if (t < end && IsDigit(*t)) {
        while (t < end && IsDigit(*t)) {
          if (exponent < 100000) exponent = exponent * 10 + (*t - '0');
          ++t;
        }
        if (exponent_negative) exponent = -exponent;
        s = t;
      }
      // else: the 'e' is not part of the number (std::from_chars agrees); the caller sees it.
    }
    const int power = exponent - fraction_digits;
    if (digits <= 19 && mantissa <= (std::uint64_t{1} << 53) && power >= -22 && power <= 22) {
      double value = static_cast<double>(mantissa);
      value = power < 0 ? value / kPow10[-power] : value * kPow10[power];
      *out = negative ? -value : value;
      return {s, NumberStatus::kOk};
    }
  }
  // Slow path. std::from_chars rejects a leading '+', and "+-1" must not become -1.
  const char* q = p;
  if (q < end && *q == '+') {
    ++q;
    if (q < end && *q == '-') return {p, NumberStatus::kNotNumber};
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(q, end, value);
  if (ec == std::errc::invalid_argument) return {p, NumberStatus::kNotNumber};
  if (ec == std::errc::result_out_of_range) return {ptr, NumberStatus::kOutOfRange};
  if (!std::isfinite(value)) return {ptr, NumberStatus::kNotFinite};
  *out = value;
  return {ptr, NumberStatus::kOk};
}

// Checks the number that starts at `p` as ParseNumber would read it, without converting it when
// that cannot change the verdict: at most 19 digits and an exponent within +-280 always give a
// finite, nonzero-or-exact-zero double (10^19 x 10^280 is finite; 10^-19 x 10^-280 is far above the
// smallest subnormal). Anything else (more digits, a larger exponent, no digit at all) is read by
// ParseNumber, so the status and end are ParseNumber's in every case.
inline NumberResult CheckNumber(const char* p, const char* end) {
  const char* s = p;
  if (s < end && (*s == '-' || *s == '+')) ++s;
  int digits = 0;
  while (s < end && IsDigit(*s)) {
    ++digits;
    ++s;
  }
  if (s < end && *s == '.') {
    ++s;
    while (s < end && IsDigit(*s)) {
      ++digits;
      ++s;
    }
  }
  if (digits > 0 && digits <= 19) {
    if (s == end || (*s != 'e' && *s != 'E')) return {s, NumberStatus::kOk};
    const char* t = s + 1;
    if (t < end && (*t == '+' || *t == '-')) ++t;
    int exponent = 0;
    int exponent_digits = 0;
    while (t < end && IsDigit(*t) && exponent_digits < 4) {
      exponent = exponent * 10 + (*t - '0');
      ++exponent_digits;
      ++t;
    }
    if (exponent_digits == 0) return {s, NumberStatus::kOk};  // the 'e' is not the number's
    if (exponent <= 280 && (t == end || !IsDigit(*t))) return {t, NumberStatus::kOk};
  }
  double unused = 0.0;
  return ParseNumber(p, end, &unused);
}

// The number of decimal digits at the start of [p, end), at most 8, read 8 bytes at a time when
// they are there (SWAR: a byte is a digit when (byte ^ '0') < 10; a carry out of a non-digit byte
// can only disturb the bytes after it, which are not counted).
inline int DigitRun8(const char* p, const char* end) {
  if (end - p >= 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    if constexpr (std::endian::native == std::endian::little) {
      const std::uint64_t x = w ^ 0x3030303030303030ull;
      const std::uint64_t bad = ((x + 0x7676767676767676ull) | x) & 0x8080808080808080ull;
      return bad == 0 ? 8 : std::countr_zero(bad) / 8;
    }
  }
  int n = 0;
  while (n < 8 && p + n < end && IsDigit(p[n])) ++n;
  return n;
}

// A run of digits at `p`: its end (counted in `digits`, up to a cap that the caller checks).
inline const char* SkipDigits(const char* p, const char* end, int* digits) {
  for (;;) {
    const int n = DigitRun8(p, end);
    p += n;
    *digits += n;
    if (n < 8 || *digits > 19) return p;
  }
}

// The common frame line, checked fast for the lazy reader: exactly `count` numbers in [p, end) (a
// line without its '\n'), each a plain decimal of at most 19 digits (optional sign, digits,
// optional '.' and digits, no exponent) followed by whitespace or the line's end. Such a number
// is always a finite double, so CheckNumber would accept it. False means "not this simple", not
// "bad": the caller then reads the line the exact way (which also words any error).
inline bool IsPlainFrameLine(const char* p, const char* end, std::size_t count) {
  std::size_t found = 0;
  for (;;) {
    while (p < end && IsSpace(*p)) ++p;
    if (p == end) return found == count;
    if (found == count) return false;
    if (*p == '-' || *p == '+') ++p;
    int digits = 0;
    p = SkipDigits(p, end, &digits);
    if (p < end && *p == '.') p = SkipDigits(p + 1, end, &digits);
    if (digits == 0 || digits > 19 || (p < end && !IsSpace(*p))) return false;
    ++found;
  }
}

}  // namespace mwarp::bvh::internal
