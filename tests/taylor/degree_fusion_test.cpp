// Polynomial degree bounds and fusion of unary constant operations (taylor_tape.hpp): the bounds
// are those derived by hand, the coefficients of polynomial and rational nodes equal their closed
// forms exactly (values chosen so that every result is a binary fraction), and fused chains give
// the same coefficients as the closed form while dispatching fewer instructions.
#include <gtest/gtest.h>

#include <cmath>

#include "core/scalar.hpp"
#include "integrators/taylor/taylor_tape.hpp"

namespace trajopt::taylor {
namespace {

constexpr int K = 12;
constexpr int inf = TaylorTape::unbounded();

// States (m, y, z, w, u): m' = −2 (a mass under constant thrust), y' = m·t, z' = y, w' = w (the
// exponential: no finite degree), u' = 1/m. Observed: F/m with F = 1, and t·t.
struct Model {
  Tape tape;
  Var t, m, y, z, w, u, f_over_m, tt;
  Model() {
    Recording rec(tape);
    t = tape.input();
    m = tape.input();
    y = tape.input();
    z = tape.input();
    w = tape.input();
    u = tape.input();
    tape.add_output(Var(-2.0));
    tape.add_output(m * t);
    tape.add_output(y);
    tape.add_output(w);
    tape.add_output(1.0 / m);
    f_over_m = 1.0 / m;
    tt = t * t;
    tape.add_output(f_over_m);
    tape.add_output(tt);
  }
};

TEST(TaylorDegrees, BoundsAreTheHandDerivedOnes) {
  Model md;
  const TaylorTape tt(md.tape, 5, K);
  EXPECT_EQ(tt.degree(md.t.id()), 1);
  EXPECT_EQ(tt.degree(md.m.id()), 1);  // m' constant
  EXPECT_EQ(tt.degree(md.y.id()), 3);  // y' = m·t has degree 2
  EXPECT_EQ(tt.degree(md.z.id()), 4);  // z' = y
  EXPECT_EQ(tt.degree(md.w.id()), inf);  // w' = w: e^t
  EXPECT_EQ(tt.degree(md.u.id()), inf);  // u' = 1/m: a logarithm
  EXPECT_EQ(tt.degree(md.f_over_m.id()), inf);
  EXPECT_EQ(tt.degree(md.tt.id()), 2);
}

TEST(TaylorDegrees, PolynomialAndRationalNodesEqualTheirClosedForms) {
  Model md;
  TaylorTape tt(md.tape, 5, K);
  // about t0 = 0.5 with m0 = 4, y0 = 1, z0 = 0.25, w0 = 1, u0 = 0
  const double t0 = 0.5, x0[5] = {4.0, 1.0, 0.25, 1.0, 0.0};
  ASSERT_EQ(tt.expand(t0, x0, true), TaylorStatus::ok);
  const double* m = tt.state_series(0);
  const double* y = tt.state_series(1);
  const double* z = tt.state_series(2);
  const double* w = tt.state_series(3);
  const double* q = tt.observed_series(0);  // 1/m
  const double* s = tt.observed_series(1);  // t²
  // m = 4 − 2τ; y' = (4 − 2τ)(0.5 + τ) = 2 + 3τ − 2τ² → y = 1 + 2τ + 1.5τ² − (2/3)τ³
  // z = 0.25 + τ + τ² + 0.5τ³ − τ⁴/6; 1/m = (1/4)·Σ (τ/2)^k; t² = 0.25 + τ + τ²; w = e^τ
  EXPECT_EQ(m[0], 4.0);
  EXPECT_EQ(m[1], -2.0);
  const double yr[] = {1.0, 2.0, 1.5, -2.0 / 3.0};
  const double zr[] = {0.25, 1.0, 1.0, 0.5, -1.0 / 6.0};
  for (int k = 0; k <= K; ++k) {
    if (k >= 2) {
      EXPECT_EQ(m[k], 0.0) << k;
    }
    EXPECT_NEAR(y[k], k <= 3 ? yr[k] : 0.0, 1e-15) << k;
    EXPECT_NEAR(z[k], k <= 4 ? zr[k] : 0.0, 1e-15) << k;
    if (k > 4) {
      EXPECT_EQ(y[k], 0.0) << k;
      EXPECT_EQ(z[k], 0.0) << k;
    }
    EXPECT_EQ(q[k], 0.25 * std::ldexp(1.0, -k)) << k;
    EXPECT_EQ(s[k], k == 0 ? 0.25 : k <= 2 ? 1.0 : 0.0) << k;
    double fact = 1.0;
    for (int j = 2; j <= k; ++j) fact *= j;
    EXPECT_NEAR(w[k], 1.0 / fact, (k + 1) * 2.3e-16 / fact) << k;  // one rounding per order (w[k] = w[k−1]/k)
  }
}

// p(x) = ((3x − 1)·x + 2)·x/4 − 5 by Horner with scale/shift chains, and q = x·x shared by two
// unary consumers (so it must not be fused away), about x = 0.5 + τ.
TEST(TaylorFusion, FusedChainsGiveTheClosedFormWithFewerInstructions) {
  Tape tape;
  Var p, r1, r2;
  {
    Recording rec(tape);
    const Var t = tape.input();
    const Var x = t * t * t + t;  // a mul chain, then p's Horner uses it
    p = (((3.0 * x - 1.0) * x + 2.0) * x) / 4.0 - 5.0;
    const Var q = x * t;  // used by two unary operations below
    r1 = q + 1.0;
    r2 = -(q * 3.0);
    tape.add_output(p);
    tape.add_output(r1);
    tape.add_output(r2);
  }
  TaylorTape tt(tape, 0, 16);
  EXPECT_LT(tt.num_instructions(), tt.num_live_operations());
  ASSERT_EQ(tt.expand(0.5, nullptr, true), TaylorStatus::ok);
  // Closed forms in τ (x = t³ + t, t = 0.5 + τ), by exact polynomial arithmetic on coefficients.
  auto mul = [](const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> c(a.size() + b.size() - 1, 0.0);
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
    return c;
  };
  auto axpc = [](std::vector<double> a, double s, double c) {
    for (double& v : a) v *= s;
    a[0] += c;
    return a;
  };
  const std::vector<double> t = {0.5, 1.0};
  const std::vector<double> x = axpc(mul(mul(t, t), t), 1.0, 0.0);
  std::vector<double> xt = x;
  xt[0] += 0.5;
  xt[1] += 1.0;  // x = t³ + t
  const auto h1 = axpc(xt, 3.0, -1.0);
  const auto h2 = axpc(mul(h1, xt), 1.0, 2.0);
  const auto h3 = axpc(mul(h2, xt), 0.25, -5.0);
  const auto q = mul(xt, t);
  for (int k = 0; k <= 16; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const double pr = ku < h3.size() ? h3[ku] : 0.0;
    const double qr = ku < q.size() ? q[ku] : 0.0;
    EXPECT_NEAR(tt.observed_series(0)[k], pr, 1e-13 * (1.0 + std::fabs(pr))) << k;
    EXPECT_EQ(tt.observed_series(1)[k], k == 0 ? qr + 1.0 : qr) << k;
    EXPECT_EQ(tt.observed_series(2)[k], -(qr * 3.0)) << k;
  }
}

// Extended low orders (TaylorTape::expand_extended): x' = x, x(0) = 1/3 has X(k) = (1/3)/k!;
// in long double the coefficients are exact to a long double's rounding (≈ 5e-20 per order),
// 2 000× below a double's, and they agree with the double expansion to the double's rounding.
TEST(TaylorExtended, LowOrdersInLongDoubleMatchTheExactSeries) {
  Tape tape;
  {
    Recording rec(tape);
    (void)tape.input();
    const Var x = tape.input();
    tape.add_output(x);
  }
  TaylorTape tt(tape, 1, 12);
  const double x0 = 1.0 / 3.0;
  ASSERT_EQ(tt.expand(0.0, &x0), TaylorStatus::ok);
  const long double xl = 1.0L / 3.0L;
  ASSERT_EQ(tt.expand_extended(6, 0.0L, &xl), TaylorStatus::ok);
  long double fact = 1.0L;
  for (int k = 0; k <= 6; ++k) {
    if (k > 0) fact *= k;
    const long double ref = (1.0L / 3.0L) / fact;
    const long double e = tt.extended_state_series(0)[k];
    EXPECT_LE(std::fabs(e - ref), (k + 1) * 1.1e-19L * ref) << k;
    EXPECT_LE(std::fabs(static_cast<long double>(tt.state_series(0)[k]) - e), (k + 1) * 2.3e-16L * ref) << k;
  }
}

}  // namespace
}  // namespace trajopt::taylor
