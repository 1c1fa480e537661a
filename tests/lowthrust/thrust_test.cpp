// Thrust models (natural cubic splines, VF thrust, |F| = ‖interpolated vector‖) and the local
// consistency of the USM7 equations of variation with the Cartesian equations of motion.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

#include "core/constants.hpp"
#include "core/usm.hpp"
#include "lowthrust_test_util.hpp"
#include "models/lowthrust_thrust.hpp"
#include "ode/lowthrust.hpp"

namespace {

using namespace trajopt;
using models::NaturalCubicSpline;

// VandenBroeck Table 7.10 (= 6.7): rows [t, F_x, F_y, F_z].
const std::vector<std::array<double, 4>> table_7_10{
    {0.0000000e+00, 1.3416408e-01, 0.0000000e+00, 6.7082039e-02}, {3.1557600e+07, 7.1754731e-02, 3.5877365e-03, 2.1526419e-02},
    {6.3115200e+07, 1.0502101e-01, 2.1004201e-02, 1.0502101e-01}, {9.4672800e+07, 1.2247449e-01, 6.1237244e-02, 6.1237244e-02},
    {1.2623040e+08, 7.5761441e-02, 1.2121831e-01, 4.5456865e-02}, {1.5778800e+08, 1.5722923e-02, 1.1792192e-01, 1.5722923e-02},
    {1.8934560e+08, 0, 0, 0},                                     {2.2090320e+08, 0, 0, 0},
    {2.5246080e+08, 1.5000000e-01, 0, 0},                         {2.8401840e+08, 4.3301270e-02, 4.3301270e-02, 4.3301270e-02},
    {3.1557600e+08, 1.7320508e-02, 1.7320508e-02, 1.7320508e-02}, {3.4713360e+08, 1.7320508e-02, 1.7320508e-02, 1.7320508e-02}};

TEST(NaturalSpline, ThreePointClosedForm) {
  // (0,0), (1,1), (2,0): M1 = −3 from M0 + 4 M1 + M2 = 6(y0 − 2y1 + y2), so s = 1.5 t − 0.5 t³ on [0, 1].
  const NaturalCubicSpline s({0.0, 1.0, 2.0}, {0.0, 1.0, 0.0});
  for (double t : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(s(t), 1.5 * t - 0.5 * t * t * t, 1e-15);
    EXPECT_NEAR(s(2.0 - t), s(t), 1e-15);  // symmetric data, symmetric spline
  }
}

TEST(NaturalSpline, MatchesDenseSolveAndIsC2Natural) {
  std::vector<double> t, y;
  for (const auto& r : table_7_10) {
    t.push_back(r[0]);
    y.push_back(r[2]);
  }
  const NaturalCubicSpline s(t, y);
  const std::size_t n = t.size();
  // independent: the full (n × n) system for the second derivatives, dense LU
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<int>(n), static_cast<int>(n));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<int>(n));
  A(0, 0) = 1.0;
  A(static_cast<int>(n) - 1, static_cast<int>(n) - 1) = 1.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const int k = static_cast<int>(i);
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    A(k, k - 1) = h0;
    A(k, k) = 2 * (h0 + h1);
    A(k, k + 1) = h1;
    b(k) = 6 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
  }
  const Eigen::VectorXd M = A.lu().solve(b);
  for (int k = 0; k + 1 < static_cast<int>(n); ++k) {
    const auto p = s.piece(k), q = s.piece(k + 1);
    const double t1 = t[static_cast<std::size_t>(k) + 1];
    EXPECT_NEAR(p.derivative(p.t0, 2), M(k), 1e-22);
    EXPECT_NEAR(p.derivative(t1, 2), M(k + 1), 1e-22);
    EXPECT_NEAR(p.derivative(t1, 0), y[static_cast<std::size_t>(k) + 1], 1e-15);  // interpolates
    if (k + 2 < static_cast<int>(n)) {
      EXPECT_NEAR(p.derivative(t1, 0), q.derivative(t1, 0), 1e-15);  // C0
      EXPECT_NEAR(p.derivative(t1, 1), q.derivative(t1, 1), 1e-22);  // C1 [N/s ~ 1e-9]
      EXPECT_NEAR(p.derivative(t1, 2), q.derivative(t1, 2), 1e-28);  // C2
    }
  }
  EXPECT_EQ(s.piece(0).derivative(t[0], 2), 0.0);  // natural ends
  EXPECT_NEAR(s.piece(static_cast<int>(n) - 2).derivative(t[n - 1], 2), 0.0, 1e-30);
  // held end values outside the table
  EXPECT_EQ(s.segment_of(-1.0), -1);
  EXPECT_EQ(s(-1.0), y.front());
  EXPECT_EQ(s(1e9), y.back());
  EXPECT_EQ(s.segment_of(t[3]), 3);
}

TEST(NaturalSpline, ReproducesLinearData) {
  const NaturalCubicSpline s({0.0, 1.0, 3.0, 7.0}, {1.0, 3.0, 7.0, 15.0});  // y = 2t + 1
  for (double t = 0; t <= 7; t += 0.37) EXPECT_NEAR(s(t), 2 * t + 1, 1e-14);
}

TEST(VfThrust, MagnitudeIsNormOfInterpolatedVectorNeverNegative) {
  const auto f = models::VfThrust::table(table_7_10);
  bool some_component_negative = false;
  for (double t = 0; t <= 3.15576e8; t += 1e5) {
    const int k = f.segment_of(t);
    const auto F = f.force(t, k);
    some_component_negative = some_component_negative || F.x < 0 || F.y < 0 || F.z < 0;
    EXPECT_GE(f.magnitude(t, k), 0.0);
    EXPECT_NEAR(f.magnitude(t, k), std::sqrt(F.x * F.x + F.y * F.y + F.z * F.z), 1e-17);
  }
  // The spline overshoots below zero between the zero rows (seed Fig. 5.8): a |F| spline would
  // make ṁ > 0 there; the norm of the vector does not (VandenBroeck §5.5).
  EXPECT_TRUE(some_component_negative);
  // knot values are the table's
  for (std::size_t i = 0; i < table_7_10.size(); ++i) {
    const auto& r = table_7_10[i];
    const auto F = f.force(r[0], f.segment_of(r[0]));
    EXPECT_NEAR(F.x, r[1], 1e-17);
    EXPECT_NEAR(F.y, r[2], 1e-17);
    EXPECT_NEAR(F.z, r[3], 1e-17);
  }
}

TEST(VfThrust, VaryingCaseFinalMassEqualsQuadratureOfThrust) {
  // m(10 y) = m0 − ∫|F| dt / (g0 Isp), by composite Simpson per knot segment (|F| is smooth
  // inside a segment), against the propagated mass of all four propagators.
  const auto f = models::VfThrust::table(table_7_10);
  const double T = 315576000.0;
  double integral = 0;
  const auto& kn = f.knots();
  for (std::size_t i = 0; i + 1 < kn.size() && kn[i] < T; ++i) {
    const double a = kn[i], b = std::min(kn[i + 1], T);
    const int n = 20000;
    const double h = (b - a) / n;
    const int k = static_cast<int>(i);
    double s = f.magnitude(a, k) + f.magnitude(b, k);
    for (int j = 1; j < n; ++j) s += (j % 2 ? 4.0 : 2.0) * f.magnitude(a + j * h, k);
    integral += s * h / 3.0;
  }
  const double m_expected = 2000.0 - integral / (constants::g0 * 3000.0);
  for (const char* method : {"tsi", "dopri87"})
    for (const char* state : {"usm7", "cartesian"}) {
      SCOPED_TRACE(std::string(method) + " " + state);
      const auto r = lowthrust_testing::run_final(
          "lowthrust_varying_earth", {std::string("integrator.method=") + method, std::string("propagation.lowthrust.state=") + state});
      ASSERT_TRUE(r.ok);
      EXPECT_NEAR(r.mass, m_expected, 1e-8);
    }
}

// d/dt of the Cartesian state mapped from USM7 (central differences along the USM7 rhs) equals
// the Cartesian rhs: checks the equations of variation (3.8) and the VF→RTN map (3.16) locally.
void check_usm_rhs_against_cartesian(const elements::KeplerElements& k, double t) {
  ode::LowThrustConfig c;
  c.initial_elements = k;
  c.thrust = models::VfThrust::table(table_7_10);
  const ode::LowThrustUsmSystem usm(c);
  const ode::LowThrustCartesianSystem cart(c);
  const auto xu = usm.initial_state();
  const auto xc = cart.initial_state();
  const ode::LowThrustMode m{c.thrust.segment_of(t)};
  std::array<double, 8> du{};
  usm.rhs(t, xu.data(), du.data(), m);
  std::array<double, 7> dc{};
  cart.rhs(t, xc.data(), dc.data(), m);
  const double h = 50.0;  // s; truncation ~h² x''' ≪ the tolerance below
  std::array<double, 8> xp{}, xm{};
  for (int i = 0; i < 8; ++i) {
    xp[static_cast<std::size_t>(i)] = xu[static_cast<std::size_t>(i)] + h * du[static_cast<std::size_t>(i)];
    xm[static_cast<std::size_t>(i)] = xu[static_cast<std::size_t>(i)] - h * du[static_cast<std::size_t>(i)];
  }
  const auto sp = usm.cartesian(xp.data()), sm_ = usm.cartesian(xm.data());
  const Vec3<double> vdot = (sp.v - sm_.v) / (2 * h), rdot = (sp.r - sm_.r) / (2 * h);
  const Vec3<double> a_cart{dc[3], dc[4], dc[5]}, v_cart{dc[0], dc[1], dc[2]};
  EXPECT_LT(norm(rdot - v_cart), 1e-9 * norm(v_cart));
  // gravity ~6e-3 m/s², thrust ~7e-5 m/s²: the thrust part must be right to ~1e-7 of itself
  const Vec3<double> a_grav = (-c.mu / std::pow(norm(Vec3<double>{xc[0], xc[1], xc[2]}), 3)) * Vec3<double>{xc[0], xc[1], xc[2]};
  EXPECT_LT(norm(vdot - a_cart), 1e-6 * norm(a_cart - a_grav)) << norm(vdot - a_cart);
  EXPECT_EQ(du[7], dc[6]);
}

TEST(LowThrustSystems, UsmRhsMatchesCartesianRhs) {
  using constants::deg;
  const double a = 1.495960829265199e+11;
  for (double t : {1.0e6, 4.0e7, 1.3e8, 2.6e8}) {
    SCOPED_TRACE(t);
    check_usm_rhs_against_cartesian({a, 1.671681163160e-2, 0.8854353079654e-3 * deg, 175.40647696473 * deg, 287.61577546182 * deg, 0.0}, t);
    check_usm_rhs_against_cartesian({a, 0.6, 169.0 * deg, 80.0 * deg, 45.0 * deg, 15.0 * deg}, t);
    check_usm_rhs_against_cartesian({a, 0.3, 60.0 * deg, 10.0 * deg, 200.0 * deg, 250.0 * deg}, t);
  }
}

TEST(LowThrustSystems, KnotsAreTimeEventsAndEndTerminates) {
  ode::LowThrustConfig c;
  c.thrust = models::VfThrust::table(table_7_10);
  const ode::LowThrustCartesianSystem s(c);
  auto m = s.initial_mode(0.0, nullptr);
  EXPECT_EQ(m.segment, 0);
  EXPECT_EQ(s.next_time_event(0.0, m), 3.1557600e+07);
  double t = 0;
  int knots = 0;
  while (true) {
    t = s.next_time_event(t, m);
    const auto a = s.on_time_event(t, nullptr, m);
    if (a.terminate) break;
    ++knots;
    EXPECT_EQ(m.segment, knots);
  }
  EXPECT_EQ(t, 315576000.0);
  EXPECT_EQ(knots, 9);  // knots 1..9 strictly inside (0, 10 y); the 10-year knot coincides with the end
}

}  // namespace
