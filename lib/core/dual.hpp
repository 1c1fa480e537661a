#pragma once
// Forward-mode dual number with P derivative directions: value v and gradient d (∂v/∂p_k,
// k < P). The models are templates over their scalar (core/scalar.hpp); with Dual<P> one
// evaluation gives a value and its derivatives along P directions at once (the sensitivity
// pass of integrators/sensitivity.hpp). P is fixed at compile time so that the direction loops
// unroll and no evaluation allocates.
#include <array>
#include <cmath>

namespace trajopt {

template <int P>
struct Dual {
  static constexpr int directions = P;
  // d before v: a copy is then one store of the directions (a whole vector register at P = 8)
  // and one of the value, so loading d back is forwarded from a single store.
  std::array<double, P> d{};
  double v = 0.0;

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: implicit, as S(0.0) and S + double require
  // The independent variable k: value x, unit derivative along direction k.
  static Dual variable(double x, int k) {
    Dual r(x);
    r.d[static_cast<std::size_t>(k)] = 1.0;
    return r;
  }
  // a·v + b·(derivative), the chain rule of every unary function (f = a, f' = b).
  static Dual chain(double value, double slope, const Dual& x) {
    Dual r(value);
    for (int k = 0; k < P; ++k) r.d[k] = slope * x.d[k];
    return r;
  }

  // this += a·b (a double): the accumulation of a linear combination.
  void add_scaled(double a, const Dual& b) {
    v += a * b.v;
    for (int k = 0; k < P; ++k) d[k] += a * b.d[k];
  }
  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int k = 0; k < P; ++k) d[k] += b.d[k];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int k = 0; k < P; ++k) d[k] -= b.d[k];
    return *this;
  }
  Dual& operator*=(const Dual& b) {
    for (int k = 0; k < P; ++k) d[k] = d[k] * b.v + v * b.d[k];
    v *= b.v;
    return *this;
  }
  Dual& operator/=(const Dual& b) {
    const double q = v / b.v, inv = 1.0 / b.v;
    for (int k = 0; k < P; ++k) d[k] = (d[k] - q * b.d[k]) * inv;
    v = q;
    return *this;
  }
  Dual& operator+=(double b) {
    v += b;
    return *this;
  }
  Dual& operator-=(double b) {
    v -= b;
    return *this;
  }
  Dual& operator*=(double b) {
    v *= b;
    for (int k = 0; k < P; ++k) d[k] *= b;
    return *this;
  }
  Dual& operator/=(double b) { return *this *= 1.0 / b; }
};

template <int P> inline Dual<P> operator+(Dual<P> a, const Dual<P>& b) { return a += b; }
template <int P> inline Dual<P> operator-(Dual<P> a, const Dual<P>& b) { return a -= b; }
template <int P> inline Dual<P> operator*(Dual<P> a, const Dual<P>& b) { return a *= b; }
template <int P> inline Dual<P> operator/(Dual<P> a, const Dual<P>& b) { return a /= b; }
template <int P> inline Dual<P> operator+(Dual<P> a, double b) { return a += b; }
template <int P> inline Dual<P> operator+(double a, Dual<P> b) { return b += a; }
template <int P> inline Dual<P> operator-(Dual<P> a, double b) { return a -= b; }
template <int P> inline Dual<P> operator-(double a, const Dual<P>& b) { return Dual<P>::chain(a - b.v, -1.0, b); }
template <int P> inline Dual<P> operator*(Dual<P> a, double b) { return a *= b; }
template <int P> inline Dual<P> operator*(double a, Dual<P> b) { return b *= a; }
template <int P> inline Dual<P> operator/(Dual<P> a, double b) { return a /= b; }
template <int P> inline Dual<P> operator/(double a, const Dual<P>& b) { return Dual<P>::chain(a / b.v, -a / (b.v * b.v), b); }
template <int P> inline Dual<P> operator-(const Dual<P>& a) { return Dual<P>::chain(-a.v, -1.0, a); }

// Found by argument-dependent lookup from trajopt::sm::* (core/scalar.hpp).
// At 0 (|V_G| on the pad) a direction along which the argument does not change keeps a zero
// derivative instead of 0·∞; one along which it does gets ∞ (the derivative does not exist).
template <int P> inline Dual<P> sqrt(const Dual<P>& a) {
  const double s = std::sqrt(a.v);
  Dual<P> r(s);
  for (int k = 0; k < P; ++k) r.d[k] = a.d[k] == 0.0 ? 0.0 : a.d[k] * (0.5 / s);
  return r;
}
template <int P> inline Dual<P> exp(const Dual<P>& a) {
  const double e = std::exp(a.v);
  return Dual<P>::chain(e, e, a);
}
template <int P> inline Dual<P> log(const Dual<P>& a) { return Dual<P>::chain(std::log(a.v), 1.0 / a.v, a); }
template <int P> inline Dual<P> sin(const Dual<P>& a) { return Dual<P>::chain(std::sin(a.v), std::cos(a.v), a); }
template <int P> inline Dual<P> cos(const Dual<P>& a) { return Dual<P>::chain(std::cos(a.v), -std::sin(a.v), a); }
template <int P> inline Dual<P> tan(const Dual<P>& a) {
  const double t = std::tan(a.v);
  return Dual<P>::chain(t, 1.0 + t * t, a);
}
template <int P> inline Dual<P> asin(const Dual<P>& a) { return Dual<P>::chain(std::asin(a.v), 1.0 / std::sqrt(1.0 - a.v * a.v), a); }
template <int P> inline Dual<P> acos(const Dual<P>& a) { return Dual<P>::chain(std::acos(a.v), -1.0 / std::sqrt(1.0 - a.v * a.v), a); }
template <int P> inline Dual<P> atan(const Dual<P>& a) { return Dual<P>::chain(std::atan(a.v), 1.0 / (1.0 + a.v * a.v), a); }
template <int P> inline Dual<P> atan2(const Dual<P>& y, const Dual<P>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  Dual<P> r(std::atan2(y.v, x.v));
  for (int k = 0; k < P; ++k) r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) / r2;
  return r;
}
template <int P> inline Dual<P> pow(const Dual<P>& a, double p) {
  const double f = std::pow(a.v, p);
  return Dual<P>::chain(f, p * std::pow(a.v, p - 1.0), a);
}

// The value of a scalar, dual or not.
inline double value_of(double x) { return x; }
template <int P> inline double value_of(const Dual<P>& x) { return x.v; }

}  // namespace trajopt
