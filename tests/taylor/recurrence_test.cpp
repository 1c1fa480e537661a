// Every recurrence of the Taylor engine against series computed independently, to order 40:
//  * closed-form Taylor coefficients of known functions (long double);
//  * compositions against the Cauchy integral formula evaluated in complex long double
//    (c_k = (1/2πi)∮ f(z)/(z−t0)^{k+1} dz by the trapezoidal rule, spectrally accurate);
//  * identities that route through different recurrences (exp(log f) = f, sin² + cos² = 1, …).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <vector>

#include "core/scalar.hpp"
#include "integrators/taylor/taylor_tape.hpp"

namespace trajopt::taylor {
namespace {

using LD = long double;
using CLD = std::complex<long double>;
constexpr int K = 40;

// Taylor coefficients c_0..c_K of f about t0, from the tape (the function of t alone: N = 0).
std::vector<double> tape_series(const std::function<Var(const Var&)>& f, double t0, int order = K) {
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    tape.add_output(f(t));
  }
  TaylorTape tt(std::move(tape), 0, order);
  const TaylorStatus s = tt.expand(t0, nullptr, true);
  EXPECT_EQ(s, TaylorStatus::ok) << to_string(s);
  const double* c = tt.observed_series(0);
  return {c, c + order + 1};
}

// |c_k − ref_k| ≤ rel·(|ref_k| + floor·ρ^{−k}): relative to the coefficient, with a floor at the
// natural size of coefficients for radius of convergence ρ (for coefficients that are ~0).
void expect_series(const std::vector<double>& c, const std::vector<LD>& ref, double rel, double rho,
                   double floor = 1e-3) {
  ASSERT_EQ(c.size(), ref.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    const LD scale = std::fabs(ref[k]) + floor * std::pow(static_cast<LD>(rho), -static_cast<LD>(k));
    EXPECT_LE(std::fabs(static_cast<LD>(c[k]) - ref[k]), rel * scale)
        << "k = " << k << ": tape " << c[k] << ", reference " << static_cast<double>(ref[k]);
  }
}

LD factorial(int k) {
  LD f = 1;
  for (int i = 2; i <= k; ++i) f *= i;
  return f;
}

// binom(α, k) (1 + t0)^{α−k}: the coefficients of (1 + t)^α about t0.
std::vector<LD> binomial_series(LD alpha, LD t0) {
  std::vector<LD> r(K + 1);
  LD b = 1;
  for (int k = 0; k <= K; ++k) {
    r[static_cast<std::size_t>(k)] = b * std::pow(1 + t0, alpha - k);
    b *= (alpha - k) / (k + 1);
  }
  return r;
}

// Cauchy integral on a circle of radius R, M points, in complex long double.
std::vector<LD> cauchy_series(const std::function<CLD(CLD)>& f, LD t0, LD R, int M = 2048) {
  std::vector<CLD> acc(K + 1, CLD(0));
  const LD pi = std::numbers::pi_v<LD>;
  for (int m = 0; m < M; ++m) {
    const LD th = 2 * pi * m / M;
    const CLD w = std::polar(R, th);
    const CLD fv = f(CLD(t0) + w);
    CLD wk = CLD(1);  // w^{−k}
    for (int k = 0; k <= K; ++k) {
      acc[static_cast<std::size_t>(k)] += fv * wk;
      wk /= w;
    }
  }
  std::vector<LD> r(K + 1);
  for (int k = 0; k <= K; ++k) r[static_cast<std::size_t>(k)] = acc[static_cast<std::size_t>(k)].real() / M;
  return r;
}

// Error of the polynomial on a disk of radius r: |c_k − ref_k| r^k ≤ tol · max_j |ref_j| r^j.
void expect_on_disk(const std::vector<double>& c, const std::vector<LD>& ref, double r, double tol) {
  LD mx = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) mx = std::max(mx, std::fabs(ref[k]) * std::pow(static_cast<LD>(r), static_cast<LD>(k)));
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const LD e = std::fabs(static_cast<LD>(c[k]) - ref[k]) * std::pow(static_cast<LD>(r), static_cast<LD>(k));
    EXPECT_LE(e, tol * mx) << "k = " << k << ": tape " << c[k] << ", reference " << static_cast<double>(ref[k]);
  }
}

// ---- closed forms ------------------------------------------------------------------------------

TEST(TaylorRecurrences, ExpOfAffineArgument) {
  const LD a = 0.3L, b = 1.7L, t0 = 0.25L;
  std::vector<LD> ref(K + 1);
  for (int k = 0; k <= K; ++k) ref[static_cast<std::size_t>(k)] = std::exp(a + b * t0) * std::pow(b, static_cast<LD>(k)) / factorial(k);
  expect_series(tape_series([](const Var& t) { return sm::exp(0.3 + 1.7 * t); }, 0.25), ref, 1e-14, 1e30, 0);
}

TEST(TaylorRecurrences, ReciprocalAndQuotient) {
  const LD t0 = 0.25L;
  std::vector<LD> inv(K + 1), quo(K + 1);
  for (int k = 0; k <= K; ++k) inv[static_cast<std::size_t>(k)] = ((k % 2) ? -1 : 1) / std::pow(1 + t0, static_cast<LD>(k + 1));
  quo = inv;
  quo[0] = (2 + t0) / (1 + t0);  // (2 + t)/(1 + t) = 1 + 1/(1 + t)
  expect_series(tape_series([](const Var& t) { return 1.0 / (1.0 + t); }, 0.25), inv, 1e-14, 1.25, 0);
  expect_series(tape_series([](const Var& t) { return (2.0 + t) / (1.0 + t); }, 0.25), quo, 1e-14, 1.25, 0);
}

TEST(TaylorRecurrences, SquareRootIsTheHalfBinomialSeries) {
  expect_series(tape_series([](const Var& t) { return sm::sqrt(1.0 + t); }, 0.2), binomial_series(0.5L, 0.2L), 1e-13, 1.2, 0);
}

TEST(TaylorRecurrences, RealPowersAreBinomialSeries) {
  for (const double alpha : {-1.5, 0.7, 2.5, -0.3, 7.25}) {
    SCOPED_TRACE(alpha);
    expect_series(tape_series([alpha](const Var& t) { return sm::pow(1.0 + t, alpha); }, 0.2),
                  binomial_series(alpha, 0.2L), 1e-13, 1.2, 0);
  }
}

TEST(TaylorRecurrences, IntegerPowersAreExactProductsEvenAtZeroBase) {
  // (t − t0)^n about t0 has the single coefficient 1 at k = n (erratum W2: no division by 0).
  for (const int n : {2, 3, 4}) {
    const auto c = tape_series([n](const Var& t) { return sm::pow(t - 0.5, static_cast<double>(n)); }, 0.5);
    for (int k = 0; k <= K; ++k) EXPECT_EQ(c[static_cast<std::size_t>(k)], k == n ? 1.0 : 0.0) << n << " " << k;
  }
}

TEST(TaylorRecurrences, LogOfOnePlusT) {
  const LD t0 = 0.3L;
  std::vector<LD> ref(K + 1);
  ref[0] = std::log(1 + t0);
  for (int k = 1; k <= K; ++k) ref[static_cast<std::size_t>(k)] = ((k % 2) ? 1 : -1) / (k * std::pow(1 + t0, static_cast<LD>(k)));
  expect_series(tape_series([](const Var& t) { return sm::log(1.0 + t); }, 0.3), ref, 1e-13, 1.3, 0);
}

TEST(TaylorRecurrences, SinAndCosOfAffineArgument) {
  const LD a = 0.4L, b = 1.3L, t0 = 0.7L, hp = std::numbers::pi_v<LD> / 2;
  std::vector<LD> s(K + 1), c(K + 1);
  for (int k = 0; k <= K; ++k) {
    const LD f = std::pow(b, static_cast<LD>(k)) / factorial(k);
    s[static_cast<std::size_t>(k)] = std::sin(a + b * t0 + k * hp) * f;
    c[static_cast<std::size_t>(k)] = std::cos(a + b * t0 + k * hp) * f;
  }
  // sin(kπ/2 + φ) may be ~0 for some k: absolute floor at the size of the coefficient envelope.
  expect_series(tape_series([](const Var& t) { return sm::sin(0.4 + 1.3 * t); }, 0.7), s, 1e-13, 1e30, 0);
  expect_series(tape_series([](const Var& t) { return sm::cos(0.4 + 1.3 * t); }, 0.7), c, 1e-13, 1e30, 0);
}

TEST(TaylorRecurrences, TanEqualsSinSeriesOverCosSeries) {
  // Reference: the closed-form sin and cos series of t about t0, divided as series in long double.
  const LD t0 = 0.4L, hp = std::numbers::pi_v<LD> / 2;
  std::vector<LD> s(K + 1), c(K + 1), q(K + 1);
  for (int k = 0; k <= K; ++k) {
    s[static_cast<std::size_t>(k)] = std::sin(t0 + k * hp) / factorial(k);
    c[static_cast<std::size_t>(k)] = std::cos(t0 + k * hp) / factorial(k);
  }
  for (int k = 0; k <= K; ++k) {
    LD v = s[static_cast<std::size_t>(k)];
    for (int j = 1; j <= k; ++j) v -= c[static_cast<std::size_t>(j)] * q[static_cast<std::size_t>(k - j)];
    q[static_cast<std::size_t>(k)] = v / c[0];
  }
  const double rho = std::numbers::pi / 2 - 0.4;  // distance to the pole at π/2
  expect_series(tape_series([](const Var& t) { return sm::tan(t); }, 0.4), q, 1e-13, rho);
}

TEST(TaylorRecurrences, AtanFromPartialFractions) {
  // atan' = 1/(1+t²) = Im[1/(t0 − i + τ)]… : coefficient m of atan' is (−1)^m Im[(t0 − i)^{−(m+1)}].
  const LD t0 = 0.5L;
  std::vector<LD> ref(K + 1);
  ref[0] = std::atan(t0);
  for (int k = 1; k <= K; ++k) {
    const int m = k - 1;
    const CLD z = std::pow(CLD(t0, -1), -(m + 1));
    ref[static_cast<std::size_t>(k)] = ((m % 2) ? -1 : 1) * z.imag() / k;
  }
  const double rho = std::sqrt(1.25);  // distance to ±i
  expect_series(tape_series([](const Var& t) { return sm::atan(t); }, 0.5), ref, 1e-13, rho);
  // atan(t) about 0: t − t³/3 + t⁵/5 − …
  std::vector<LD> r0(K + 1, 0);
  for (int k = 1; k <= K; k += 2) r0[static_cast<std::size_t>(k)] = (((k - 1) / 2) % 2 ? -1.0L : 1.0L) / k;
  expect_series(tape_series([](const Var& t) { return sm::atan(t); }, 0.0), r0, 1e-14, 1.0);
}

TEST(TaylorRecurrences, AsinAndAcosFromTheirDerivativeSeries) {
  // asin' = (1 − t)^{−1/2} (1 + t)^{−1/2}: Cauchy product of two binomial series in long double.
  const LD t0 = 0.3L;
  std::vector<LD> p(K + 1), m(K + 1), d(K + 1, 0);
  LD b = 1;
  for (int k = 0; k <= K; ++k) {
    p[static_cast<std::size_t>(k)] = b * std::pow(1 + t0, -0.5L - k);            // (1 + t)^{−1/2}
    m[static_cast<std::size_t>(k)] = b * std::pow(1 - t0, -0.5L - k) * ((k % 2) ? -1 : 1);  // (1 − t)^{−1/2}
    b *= (-0.5L - k) / (k + 1);
  }
  for (int k = 0; k <= K; ++k)
    for (int j = 0; j <= k; ++j) d[static_cast<std::size_t>(k)] += p[static_cast<std::size_t>(j)] * m[static_cast<std::size_t>(k - j)];
  std::vector<LD> as(K + 1), ac(K + 1);
  as[0] = std::asin(t0);
  ac[0] = std::acos(t0);
  for (int k = 1; k <= K; ++k) {
    as[static_cast<std::size_t>(k)] = d[static_cast<std::size_t>(k - 1)] / k;
    ac[static_cast<std::size_t>(k)] = -as[static_cast<std::size_t>(k)];
  }
  expect_series(tape_series([](const Var& t) { return sm::asin(t); }, 0.3), as, 1e-12, 0.7);
  expect_series(tape_series([](const Var& t) { return sm::acos(t); }, 0.3), ac, 1e-12, 0.7);
}

TEST(TaylorRecurrences, Atan2RecoversAPolynomialAngle) {
  // y = ρ(t) sin θ(t), x = ρ(t) cos θ(t) with θ = 0.3 + t + 0.2t², ρ = e^{0.1t}: atan2(y, x) = θ.
  const double t0 = 0.6;
  const auto c = tape_series(
      [](const Var& t) {
        const Var th = 0.3 + t + 0.2 * sm::square(t);
        const Var r = sm::exp(0.1 * t);
        return sm::atan2(r * sm::sin(th), r * sm::cos(th));
      },
      t0);
  std::vector<LD> ref(K + 1, 0);
  ref[0] = 0.3L + t0 + 0.2L * t0 * t0;
  ref[1] = 1 + 0.4L * t0;
  ref[2] = 0.2L;
  expect_series(c, ref, 1e-13, 1.0, 1e-2);
  // and in the other half-planes (atan2's branch)
  const auto c2 = tape_series([](const Var& t) { return sm::atan2(-sm::sin(t), -sm::cos(t)); }, 0.5);
  EXPECT_NEAR(c2[0], 0.5 - std::numbers::pi, 1e-15);
  EXPECT_NEAR(c2[1], 1.0, 1e-15);
  for (int k = 2; k <= K; ++k) EXPECT_NEAR(c2[static_cast<std::size_t>(k)], 0.0, 1e-15) << k;
}

TEST(TaylorRecurrences, ProductsOfPolynomialsAreExact) {
  // (1 + 2t)(3 − t + t²) = 3 + 5t − t² + 2t³, about 0; square (1 + t)² = 1 + 2t + t².
  const auto c = tape_series([](const Var& t) { return (1.0 + 2.0 * t) * (3.0 - t + sm::square(t)); }, 0.0);
  const double ref[] = {3, 5, -1, 2};
  for (int k = 0; k <= K; ++k) EXPECT_EQ(c[static_cast<std::size_t>(k)], k < 4 ? ref[k] : 0.0) << k;
  const auto s = tape_series([](const Var& t) { return sm::square(1.0 + t); }, 0.0);
  for (int k = 0; k <= K; ++k) EXPECT_EQ(s[static_cast<std::size_t>(k)], k == 0 ? 1.0 : k == 1 ? 2.0 : k == 2 ? 1.0 : 0.0) << k;
}

// ---- compositions against the Cauchy integral ----------------------------------------------------

CLD composition_c(CLD t) {
  const CLD u = std::sin(t);
  return std::exp(u) * std::sqrt(2.0L + std::cos(t)) / (3.0L + t * t) + std::log(2.0L + u) - std::atan(0.5L * t) +
         std::pow(1.5L + u * std::cos(t), CLD(-0.7L));
}
Var composition_v(const Var& t) {
  const Var u = sm::sin(t);
  return sm::exp(u) * sm::sqrt(2.0 + sm::cos(t)) / (3.0 + t * t) + sm::log(2.0 + u) - sm::atan(0.5 * t) +
         sm::pow(1.5 + u * sm::cos(t), -0.7);
}

TEST(TaylorRecurrences, CompositionMatchesTheCauchyIntegral) {
  // Nearest singularity: 1.5 + sin t cos t = 0 (|Im t| ≈ 0.55) — the disk radii stay inside it.
  const double t0 = 0.2;
  const auto ref = cauchy_series(composition_c, t0, 0.45L, 4096);
  const auto c = tape_series(composition_v, t0);
  expect_on_disk(c, ref, 0.45, 1e-13);
}

TEST(TaylorRecurrences, TrigAndInverseCompositionMatchesTheCauchyIntegral) {
  const double t0 = -0.3;
  auto fc = [](CLD t) {
    const CLD g = 0.4L * std::sin(t) + 0.1L * t;
    return std::tan(g) * std::acos(0.5L * g) + std::asin(g) / std::cos(g) - std::atan(g * g);
  };
  auto fv = [](const Var& t) {
    const Var g = 0.4 * sm::sin(t) + 0.1 * t;
    return sm::tan(g) * sm::acos(0.5 * g) + sm::asin(g) / sm::cos(g) - sm::atan(g * g);
  };
  const auto ref = cauchy_series(fc, t0, 0.8L, 4096);
  expect_on_disk(tape_series(fv, t0), ref, 0.8, 1e-13);
}

// ---- identities through different recurrences ----------------------------------------------------

void expect_identity(const std::function<Var(const Var&)>& lhs, const std::function<Var(const Var&)>& rhs, double t0,
                     double r, double tol) {
  const auto a = tape_series(lhs, t0), b = tape_series(rhs, t0);
  std::vector<LD> ref(b.begin(), b.end());
  expect_on_disk(a, ref, r, tol);
}

TEST(TaylorRecurrences, IdentitiesAcrossRecurrences) {
  auto f = [](const Var& t) { return 2.0 + sm::sin(t) + 0.3 * sm::square(t); };
  expect_identity([&](const Var& t) { return sm::exp(sm::log(f(t))); }, f, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::square(sm::sqrt(f(t))); }, f, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::pow(f(t), 1.7) * sm::pow(f(t), -0.7); }, f, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::exp(0.37 * sm::log(f(t))); }, [&](const Var& t) { return sm::pow(f(t), 0.37); },
                  0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::square(sm::sin(f(t))) + sm::square(sm::cos(f(t))); },
                  [](const Var&) { return Var(1.0); }, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::tan(f(t) - 2.0); },
                  [&](const Var& t) { return sm::sin(f(t) - 2.0) / sm::cos(f(t) - 2.0); }, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::atan(sm::tan(0.5 * f(t) - 1.0)); },
                  [&](const Var& t) { return 0.5 * f(t) - 1.0; }, 0.3, 0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::asin(sm::sin(f(t) - 2.0)); }, [&](const Var& t) { return f(t) - 2.0; }, 0.3,
                  0.5, 1e-13);
  expect_identity([&](const Var& t) { return sm::acos(sm::cos(f(t) - 1.0)); }, [&](const Var& t) { return f(t) - 1.0; }, 0.3,
                  0.5, 1e-13);
  expect_identity([&](const Var& t) { return f(t) / sm::exp(t); }, [&](const Var& t) { return f(t) * sm::exp(-t); }, 0.3, 0.5,
                  1e-13);
}

// ---- failures are reported, not NaN -------------------------------------------------------------

TaylorStatus status_of(const std::function<Var(const Var&)>& f, double t0, int* node_op = nullptr) {
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    tape.add_output(f(t));
  }
  TaylorTape tt(std::move(tape), 0, 10);
  const TaylorStatus s = tt.expand(t0, nullptr, true);
  if (node_op != nullptr && tt.failed_node() >= 0)
    *node_op = static_cast<int>(tt.tape().nodes()[static_cast<std::size_t>(tt.failed_node())].op);
  return s;
}

TEST(TaylorRecurrences, ExactZerosAreReportedWithTheFailingNode) {
  int op = -1;
  // √(t³) at t = 0: an odd-order zero, √ has no (even one-sided) power series there.
  EXPECT_EQ(status_of([](const Var& t) { return sm::sqrt(t * sm::square(t)); }, 0.0, &op), TaylorStatus::zero_sqrt);
  EXPECT_EQ(op, static_cast<int>(Op::sqrt));
  EXPECT_EQ(status_of([](const Var& t) { return sm::sqrt(t); }, 0.0), TaylorStatus::zero_sqrt);
  EXPECT_EQ(status_of([](const Var& t) { return sm::sqrt(-1.0 * sm::square(t)); }, 0.0), TaylorStatus::domain);
  EXPECT_EQ(status_of([](const Var& t) { return 1.0 / (t - 1.0); }, 1.0), TaylorStatus::zero_divisor);
  EXPECT_EQ(status_of([](const Var& t) { return sm::exp(t) / sm::sin(t); }, 0.0), TaylorStatus::zero_divisor);
  EXPECT_EQ(status_of([](const Var& t) { return sm::pow(t, 1.5); }, 0.0), TaylorStatus::zero_pow_base);
  EXPECT_EQ(status_of([](const Var& t) { return sm::log(t); }, 0.0), TaylorStatus::zero_divisor);
  EXPECT_EQ(status_of([](const Var& t) { return sm::log(t); }, -1.0), TaylorStatus::domain);
  EXPECT_EQ(status_of([](const Var& t) { return sm::sqrt(t); }, -1.0), TaylorStatus::domain);
  EXPECT_EQ(status_of([](const Var& t) { return sm::asin(t); }, 1.0), TaylorStatus::zero_sqrt);
  EXPECT_EQ(status_of([](const Var& t) { return sm::acos(t); }, 1.5), TaylorStatus::domain);
  EXPECT_EQ(status_of([](const Var& t) { return sm::atan2(t, t); }, 0.0), TaylorStatus::zero_divisor);
  EXPECT_EQ(status_of([](const Var& t) { return sm::pow(t, 3.0) + sm::pow(t, -2.0) * 0.0; }, 0.0), TaylorStatus::ok);
}

// ---- one-sided square roots of even-order zeros (start from rest) -------------------------------

// Series of √f about t0 = 0 where f = t^{2m} u(t), u(0) > 0: for t ≥ 0, √f = t^m √u. The tape's
// coefficients of orders ≤ K − m are exact (taylor_tape.hpp); compared with closed forms.
std::vector<double> one_sided_series(const std::function<Var(const Var&)>& f, int* sweeps = nullptr, bool one_sided = true) {
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    tape.add_output(f(t));
  }
  TaylorTape tt(std::move(tape), 0, K);
  tt.set_one_sided_sqrt(one_sided);
  const TaylorStatus s = tt.expand(0.0, nullptr, true);
  if (sweeps != nullptr) *sweeps = tt.last_sweeps();
  if (s != TaylorStatus::ok) return {};
  const double* c = tt.observed_series(0);
  return {c, c + K + 1};
}

TEST(TaylorRecurrences, OneSidedSqrtOfEvenOrderZerosIsTheShiftedSeries) {
  // √(t²) = t (t ≥ 0)
  auto c = one_sided_series([](const Var& t) { return sm::sqrt(sm::square(t)); });
  ASSERT_EQ(c.size(), static_cast<std::size_t>(K + 1));
  for (int k = 0; k < K; ++k) EXPECT_EQ(c[static_cast<std::size_t>(k)], k == 1 ? 1.0 : 0.0) << k;
  // √(t²(1 + t)) = t √(1 + t): coefficient k is binom(1/2, k − 1)
  c = one_sided_series([](const Var& t) { return sm::sqrt(sm::square(t) * (1.0 + t)); });
  ASSERT_FALSE(c.empty());
  const auto b = binomial_series(0.5L, 0.0L);
  EXPECT_EQ(c[0], 0.0);
  for (int k = 1; k <= K - 1; ++k)
    EXPECT_NEAR(c[static_cast<std::size_t>(k)], static_cast<double>(b[static_cast<std::size_t>(k - 1)]),
                1e-15 * std::fabs(static_cast<double>(b[static_cast<std::size_t>(k - 1)])) + 1e-300)
        << k;
  // m = 2: √(t⁴ (4 + t)) = t² · 2 √(1 + t/4): coefficient k is 2 binom(1/2, k − 2) 4^{−(k−2)}
  c = one_sided_series([](const Var& t) { return sm::sqrt(sm::square(sm::square(t)) * (4.0 + t)); });
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  for (int k = 2; k <= K - 2; ++k) {
    const LD ref = 2 * b[static_cast<std::size_t>(k - 2)] * std::pow(0.25L, static_cast<LD>(k - 2));
    EXPECT_NEAR(c[static_cast<std::size_t>(k)], static_cast<double>(ref), 1e-15 * std::fabs(static_cast<double>(ref)) + 1e-300) << k;
  }
  // √((t + t²)² (1 + t/2)) = (t + t²) √(1 + t/2) for t ≥ 0 — a composite argument (product,
  // square, shift): coefficient k is binom(1/2, k−1) 2^{1−k} + binom(1/2, k−2) 2^{2−k}
  c = one_sided_series([](const Var& t) { return sm::sqrt(sm::square(t + sm::square(t)) * (1.0 + 0.5 * t)); });
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0], 0.0);
  for (int k = 1; k <= K - 1; ++k) {
    LD ref = b[static_cast<std::size_t>(k - 1)] * std::pow(0.5L, static_cast<LD>(k - 1));
    if (k >= 2) ref += b[static_cast<std::size_t>(k - 2)] * std::pow(0.5L, static_cast<LD>(k - 2));
    EXPECT_NEAR(c[static_cast<std::size_t>(k)], static_cast<double>(ref), 4e-15 * std::fabs(static_cast<double>(ref)) + 1e-300) << k;
  }
  // switched off: the old explicit failure
  int sweeps = 0;
  EXPECT_TRUE(one_sided_series([](const Var& t) { return sm::sqrt(sm::square(t)); }, &sweeps, false).empty());
}

}  // namespace
}  // namespace trajopt::taylor
