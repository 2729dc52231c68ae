// parsers/common/decimal_float.h: the fast path gives std::from_chars's float bit for bit, ends
// where from_chars ends, and declines (nullptr) whatever it does not handle.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "parsers/common/decimal_float.h"

namespace p25::parsers {
namespace {

// Checks one string: when the fast path takes it, from_chars must agree on the value's bits and
// on the end. Returns whether the fast path took it.
bool Agrees(const std::string& s) {
  const char* b = s.data();
  const char* e = b + s.size();
  float fast = 0;
  const char* fe = ParseDecimalFloat(b, e, &fast);
  if (!fe) return false;
  float ref = 0;
  auto r = std::from_chars(b, e, ref);
  EXPECT_EQ(r.ec, std::errc()) << s;
  EXPECT_EQ(fe, r.ptr) << s;
  uint32_t a, c;
  std::memcpy(&a, &fast, 4);
  std::memcpy(&c, &ref, 4);
  EXPECT_EQ(a, c) << s << ": " << fast << " vs " << ref;
  return true;
}

TEST(DecimalFloat, MatchesFromCharsOnTheNumbersSceneFilesHold) {
  std::mt19937_64 rng(25);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exp10(-30, 30);
  size_t taken = 0, total = 0;
  char buf[64];
  for (int i = 0; i < 400000; ++i) {
    const double v = unit(rng) * std::pow(10.0, exp10(rng));
    // The forms exporters write: shortest float, %g at 6 and 9 digits, fixed, 17-digit doubles.
    const float f = static_cast<float>(v);
    auto tc = std::to_chars(buf, buf + sizeof buf, f);
    for (const std::string& s :
         {std::string(buf, tc.ptr), (std::snprintf(buf, sizeof buf, "%g", v), std::string(buf)),
          (std::snprintf(buf, sizeof buf, "%.9g", v), std::string(buf)),
          (std::snprintf(buf, sizeof buf, "%.6f", v), std::string(buf)),
          (std::snprintf(buf, sizeof buf, "%.17g", v), std::string(buf)),
          (std::snprintf(buf, sizeof buf, "%.3E", v), std::string(buf))}) {
      ++total;
      taken += Agrees(s);
      if (HasFailure()) return;
    }
  }
  // Half-way points of two floats written exactly (decimal digits of (f + next) / 2): the double
  // rounding case the fast path must decline or get right.
  std::uniform_int_distribution<uint32_t> fbits(0x3f000000u, 0x41000000u);  // 0.5 .. 8
  for (int i = 0; i < 200000; ++i) {
    const uint32_t u = fbits(rng);
    float lo, hi;
    std::memcpy(&lo, &u, 4);
    const uint32_t u1 = u + 1;
    std::memcpy(&hi, &u1, 4);
    std::snprintf(buf, sizeof buf, "%.20g", (static_cast<double>(lo) + hi) / 2);
    ++total;
    taken += Agrees(buf);
    std::snprintf(buf, sizeof buf, "%.17g", (static_cast<double>(lo) + hi) / 2);
    ++total;
    taken += Agrees(buf);
    if (HasFailure()) return;
  }
  std::printf("fast path took %zu of %zu strings\n", taken, total);
  EXPECT_GT(taken, total / 2);  // it is the common case
}

TEST(DecimalFloat, FormsAndWhereTheyEnd) {
  for (const char* s :
       {"0", "-0", "1.", ".5", "-.5", "5e3", "5E-3", "1.5e+2", "0.000123829", "3.4028234e38",
        "1.17549435e-38", "123456789012345678", "2.5 3", "7,", "1e", "1e+", "1.5f", "0e999"}) {
    Agrees(s);
  }
  float v = 42;
  for (const char* s : {"", "-", ".", "-.", "e5", "inf", "nan", "+1", "12345678901234567890",
                        "1e40", "1e-40", "1e99999999999"}) {
    EXPECT_EQ(ParseDecimalFloat(s, s + std::strlen(s), &v), nullptr) << s;
  }
  EXPECT_EQ(v, 42);  // nothing written when declined
  const char* t = "2.5 3";
  EXPECT_EQ(ParseDecimalFloat(t, t + 5, &v), t + 3);
  EXPECT_EQ(v, 2.5f);
  const char* z = "0e999";  // zero with any exponent is zero
  EXPECT_EQ(ParseDecimalFloat(z, z + 5, &v), z + 5);
  EXPECT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace p25::parsers
