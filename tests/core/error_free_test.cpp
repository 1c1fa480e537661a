// Error-free transformations (core/error_free.hpp) against their definitions: a + b = s + e and
// a·b = p + e exactly. The references are independent of the code under test: the exact error
// of a product is fma(a, b, −p) (one rounding of the exact a·b − p, which is representable), and
// that of a sum is checked in long double where |a|, |b| are close enough in magnitude for
// a + b to be exact in 64 bits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error_free.hpp"

namespace trajopt {
namespace {

TEST(ErrorFree, TwoProductErrorIsTheExactRoundingErrorOfTheProduct) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-300, 300);
  int nonzero = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = std::ldexp(mant(gen), expo(gen)), b = std::ldexp(mant(gen), expo(gen) / 2);
    const double p = a * b;
    if (!std::isfinite(p) || std::abs(p) < 1e-290) continue;  // no overflow, no underflow
    const double e = two_product_error(a, b, p);
    ASSERT_EQ(e, std::fma(a, b, -p)) << a << " * " << b;
    nonzero += e != 0.0;
  }
  EXPECT_GT(nonzero, 100000);  // the test exercises inexact products
  // operands beyond the splitting's range still give the exact error (through fma)
  const double big = 0x1p1000 * 1.000000001, small = 0x1p-40 * 3.3;
  EXPECT_EQ(two_product_error(big, small, big * small), std::fma(big, small, -(big * small)));
}

TEST(ErrorFree, TwoSumErrorIsTheExactRoundingErrorOfTheSum) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> shift(0, 8);
  int nonzero = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = mant(gen) * 1e6, b = std::ldexp(mant(gen) * 1e6, -shift(gen));
    const double r = std::abs(b / a);
    if (!(r >= 0x1p-9 && r <= 0x1p1)) continue;  // the exact sum then fits long double's 64 bits
    const double s = a + b;
    const double e = two_sum_error(a, b, s);
    const long double exact = static_cast<long double>(a) + static_cast<long double>(b);
    ASSERT_EQ(static_cast<long double>(s) + static_cast<long double>(e), exact) << a << " + " << b;
    // either argument order
    ASSERT_EQ(two_sum_error(b, a, s), e);
    nonzero += e != 0.0;
  }
  EXPECT_GT(nonzero, 100000);
}

}  // namespace
}  // namespace trajopt
