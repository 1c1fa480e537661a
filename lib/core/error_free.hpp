#pragma once
// Error-free transformations of floating-point arithmetic (Ogita, Rump & Oishi 2005): the exact
// rounding error of a sum or a product as a double, for compensated sums and Horner schemes.
#include <cmath>

namespace trajopt {

// a + b = s + e exactly, s = fl(a + b) (Knuth's TwoSum, any order of magnitude).
inline double two_sum_error(double a, double b, double s) {
  const double bb = s - a;
  return (a - (s - bb)) + (b - bb);
}

// a·b = p + e exactly, p = fl(a·b), barring overflow and underflow. With a hardware FMA (the
// compiler says so by __FP_FAST_FMA) e = fma(a, b, −p); without one, Dekker's product with
// Veltkamp's splitting, the same e (it is unique) in ~17 inline operations instead of a call to
// libm's software fma. The splitting needs |a|, |b| < 2^996; larger operands use fma.
inline double two_product_error(double a, double b, double p) {
#ifdef __FP_FAST_FMA
  return std::fma(a, b, -p);
#else
  constexpr double big = 0x1p996;
  if (!(std::abs(a) < big && std::abs(b) < big)) return std::fma(a, b, -p);
  constexpr double split = 134217729.0;  // 2^27 + 1
  const double ca = split * a, cb = split * b;
  const double ah = ca - (ca - a), al = a - ah;
  const double bh = cb - (cb - b), bl = b - bh;
  return ((ah * bh - p) + ah * bl + al * bh) + al * bl;
#endif
}

}  // namespace trajopt
