// JsonWriter's numbers: the shortest text that reads back (strtod) as the same double, so a grid
// angle of 0.3 deg is written "0.3", and no large value is written as an integer literal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "freeswing/core/json_writer.hpp"

using freeswing::JsonWriter;

namespace {
std::string text(double x) {
  JsonWriter j;
  j.value(x);
  return j.str();
}
}  // namespace

TEST(JsonNumbers, ShortestRoundTrip) {
  EXPECT_EQ(text(0.3), "0.3");
  EXPECT_EQ(text(3 * 0.1), "0.30000000000000004");  // a different double: all its digits
  EXPECT_EQ(text(66.0), "66");
  EXPECT_EQ(text(-1.5), "-1.5");
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> e(-300, 300);
  for (int k = 0; k < 20000; ++k) {
    const double x = std::ldexp(u(g), e(g));
    const std::string t = text(x);
    EXPECT_EQ(std::strtod(t.c_str(), nullptr), x) << t;
    if (std::abs(x) >= 1e17) EXPECT_NE(t.find('e'), std::string::npos) << t;  // not an integer literal
  }
}

TEST(JsonNumbers, NonFiniteIsNull) {
  EXPECT_EQ(text(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(text(std::nan("")), "null");
}
