// Decimal text to float32, correctly rounded, fast for the numbers scene files are made of.
//
// XML scene arrays are hundreds of thousands of short decimals ("-1.23829e-08", "0.5703411");
// std::from_chars spent a third of the COLLADA reader's time on them (stormtrooper.dae, session
// 11). ParseDecimalFloat takes the common case on a fast path and hands everything else back:
//   [-]digits[.digits][(e|E)[+|-]digits] with at most 19 digits and a value whose decimal
//   exponent keeps it exact in double arithmetic (Clinger: mantissa <= 2^53, |10^e| <= 10^22),
//   computed as one IEEE multiplication or division of exact operands (correctly rounded to
//   double), then rounded to float. That second rounding equals the direct one unless the double
//   lies exactly half-way between two floats (the nearest double to a value cannot have a float
//   half-way point strictly between itself and the value), so that case, values outside the
//   normal float range, and every other form (inf, nan, more digits) return nullptr: the caller
//   falls back to std::from_chars. The result is therefore bit for bit std::from_chars's
//   (tests/unit/parsers/common_decimal_float_test.cc checks millions of strings).
#pragma once

#include <cstdint>
#include <cstring>

namespace p25::parsers {

// Parses a number at [p, end); returns the end of its text and sets *out, or nullptr when the
// fast path does not apply (nothing is written then).
inline const char* ParseDecimalFloat(const char* p, const char* end, float* out) {
  static constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* s = p;
  bool negative = false;
  if (s < end && *s == '-') {
    negative = true;
    ++s;
  }
  uint64_t m = 0;
  int digits = 0, frac = 0;
  const char* d0 = s;
  while (s < end && static_cast<unsigned>(*s - '0') < 10) {
    m = m * 10 + static_cast<unsigned>(*s - '0');
    ++digits;
    ++s;
  }
  const bool int_part = s != d0;
  if (s < end && *s == '.') {
    ++s;
    const char* f0 = s;
    while (s < end && static_cast<unsigned>(*s - '0') < 10) {
      m = m * 10 + static_cast<unsigned>(*s - '0');
      ++digits;
      ++s;
    }
    frac = static_cast<int>(s - f0);
  }
  if (!int_part && frac == 0) return nullptr;   // "", "-", ".", "inf", "nan"...
  if (digits > 19) return nullptr;              // m may have wrapped
  int e10 = -frac;
  if (s < end && (*s == 'e' || *s == 'E')) {
    const char* e = s + 1;
    bool eneg = false;
    if (e < end && (*e == '-' || *e == '+')) {
      eneg = *e == '-';
      ++e;
    }
    if (e >= end || static_cast<unsigned>(*e - '0') >= 10) return nullptr;  // "1e": not ours
    int x = 0;
    while (e < end && static_cast<unsigned>(*e - '0') < 10) {
      if (x < 100000) x = x * 10 + (*e - '0');
      ++e;
    }
    e10 += eneg ? -x : x;
    s = e;
  }
  double d;
  if (m == 0) {
    d = 0;
  } else {
    if (m > (uint64_t{1} << 53) || e10 < -22 || e10 > 22) return nullptr;
    d = e10 < 0 ? static_cast<double>(m) / kPow10[-e10] : static_cast<double>(m) * kPow10[e10];
    if (!(d >= 1.1754943508222875e-38 && d <= 3.4028234663852886e38)) return nullptr;
    uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    if ((bits & ((uint64_t{1} << 29) - 1)) == (uint64_t{1} << 28)) return nullptr;  // half-way
  }
  const float f = static_cast<float>(d);
  *out = negative ? -f : f;
  return s;
}

}  // namespace p25::parsers
