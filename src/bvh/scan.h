// Internal to src/bvh: character classes and the number scanner shared by the parser and writer.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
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

}  // namespace mwarp::bvh::internal
