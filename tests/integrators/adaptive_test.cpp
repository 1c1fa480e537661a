// Adaptive embedded pairs: tolerance control on the oscillator and on Kepler (energy and the
// analytic solution, 1 and 100 periods), failure statuses, and an independent cross-check with
// Boost.odeint's runge_kutta_fehlberg78 on the same Kepler problem.
#include <gtest/gtest.h>

#include <array>
#include "support/boost_odeint.hpp"
#include <cmath>
#include <cstdio>
#include <numbers>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"

namespace trajopt::integrators::rk {
namespace {

using testsys::Kepler;
using testsys::KeplerOrbit;
using testsys::Oscillator;
using Vec6 = Eigen::Matrix<double, 6, 1>;

ToleranceSettings uniform_tol(double rtol, double atol) {
  ToleranceSettings t;
  t.rtol = rtol;
  t.atol_position_m = t.atol_velocity_mps = t.atol_mass_kg = t.atol_other = atol;
  return t;
}

template <class T>
double oscillator_error(double tol, double periods, IntegratorCounters* c = nullptr) {
  Oscillator sys;
  EmbeddedStepper<Oscillator, T> st(uniform_tol(tol, tol));
  Eigen::Vector2d x0(1.0, 0.0);
  PropagateOptions opt;
  opt.t_end = 2.0 * std::numbers::pi * periods;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::ok) << r.message;
  if (c) *c = r.counters;
  return std::hypot(r.x[0] - std::cos(opt.t_end), r.x[1] + std::sin(opt.t_end));
}

template <class T>
void check_oscillator_tolerance() {
  for (double periods : {1.0, 100.0}) {
    IntegratorCounters c;
    const double e6 = oscillator_error<T>(1e-6, periods);
    const double e10 = oscillator_error<T>(1e-10, periods, &c);
    std::printf("  %-8s oscillator %5.0f periods: err(1e-6) = %.2e, err(1e-10) = %.2e (%lld steps, "
                "%lld rejected, %lld rhs)\n",
                std::string(T::name).c_str(), periods, e6, e10, static_cast<long long>(c.steps),
                static_cast<long long>(c.rejected_steps),
                static_cast<long long>(c.rhs_evaluations));
    // global error within an order of magnitude of tol per period (local errors ≤ tol add up)
    EXPECT_LT(e6, 10.0 * 1e-6 * periods) << T::name;
    EXPECT_LT(e10, 10.0 * 1e-10 * periods) << T::name;
    // the tolerance actually controls the error: 1e4 tighter ⇒ at least 1e2 smaller
    EXPECT_GT(e6 / e10, 100.0) << T::name;
  }
}

TEST(Adaptive, OscillatorToleranceRKF45) { check_oscillator_tolerance<RKF45>(); }
TEST(Adaptive, OscillatorToleranceRKF78) { check_oscillator_tolerance<RKF78>(); }
TEST(Adaptive, OscillatorToleranceDOPRI87) { check_oscillator_tolerance<DOPRI87>(); }

// Mars orbit, a = 3896 km (500 km altitude), e = 0.1, periapsis on +x.
const KeplerOrbit kOrbit{4.2828314e13, 3.896e6, 0.1};

Vec6 kepler_state(double t) {
  const auto s = kOrbit.state(t);
  Vec6 x;
  for (int i = 0; i < 6; ++i) x[i] = s[static_cast<std::size_t>(i)];
  return x;
}

double energy(const Vec6& x) {
  return 0.5 * x.tail<3>().squaredNorm() - kOrbit.mu / x.head<3>().norm();
}

struct KeplerRun {
  double pos_rel_err, energy_rel_err;
  IntegratorCounters c;
  Vec6 x;
};

template <class T>
KeplerRun run_kepler(double rtol, double periods, Propagated which = T::default_propagated) {
  Kepler sys;
  sys.mu = kOrbit.mu;
  ToleranceSettings tol;
  tol.rtol = rtol;
  tol.atol_position_m = rtol * 1.0;     // 1 m scale: position error relative to ~4e6 m dominates
  tol.atol_velocity_mps = rtol * 1e-3;
  StepControl ctl;
  ctl.initial_step_s = 10.0;
  EmbeddedStepper<Kepler, T> st(tol, ctl, which);
  PropagateOptions opt;
  opt.t_end = periods * kOrbit.period();
  const Vec6 x0 = kepler_state(0.0);
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::ok) << r.message;
  const Vec6 xe = kepler_state(opt.t_end);
  const Vec6 xr = r.x;
  return {(xr.head<3>() - xe.head<3>()).norm() / xe.head<3>().norm(),
          std::abs(energy(r.x) / energy(x0) - 1.0), r.counters, r.x};
}

template <class T>
void check_kepler(double rtol, double periods, double max_pos_rel,
                  Propagated which = T::default_propagated) {
  const KeplerRun k = run_kepler<T>(rtol, periods, which);
  std::printf("  %-8s %s rtol %.0e, %5.0f periods: position rel. err %.2e, energy rel. err %.2e, "
              "%lld steps, %lld rejected, %lld rhs\n",
              std::string(T::name).c_str(), which == Propagated::high ? "high" : "low ", rtol,
              periods, k.pos_rel_err, k.energy_rel_err, static_cast<long long>(k.c.steps),
              static_cast<long long>(k.c.rejected_steps),
              static_cast<long long>(k.c.rhs_evaluations));
  EXPECT_LT(k.pos_rel_err, max_pos_rel) << T::name;
  // Tolerance proportionality ("order of magnitude"): one period takes ~100–250 steps whose
  // local errors ≤ rtol·|x| add up, so ≤ 100·rtol per period. The energy error then grows
  // linearly; the along-track error grows quadratically (energy error → period error → phase
  // drift), hence the n² in the position bound.
  const double n = std::max(1.0, periods);
  EXPECT_LT(k.energy_rel_err, 100.0 * rtol * n) << T::name;
  if (which == Propagated::high) {
    EXPECT_LT(k.pos_rel_err, 100.0 * rtol * n * n) << T::name;
  }
}

// SPEC §7 / issue 3: RKF7(8) at 1e-13 keeps the position within 1e-6 relative after 100 periods.
TEST(Adaptive, KeplerRKF78_1e13_100Periods) {
  check_kepler<RKF78>(1e-13, 1.0, 1e-10);
  check_kepler<RKF78>(1e-13, 100.0, 1e-6);
  check_kepler<RKF78>(1e-13, 100.0, 1e-6, Propagated::low);  // the classical 7th-order variant
}
TEST(Adaptive, KeplerDOPRI87) {
  check_kepler<DOPRI87>(1e-13, 1.0, 1e-10);
  check_kepler<DOPRI87>(1e-13, 100.0, 1e-6);
}
TEST(Adaptive, KeplerRKF45) {
  check_kepler<RKF45>(1e-10, 1.0, 1e-8);
  check_kepler<RKF45>(1e-10, 100.0, 1e-4);
}

// Independent implementation: Boost.odeint RKF78 (controlled, same tolerances; its error norm
// adds dt·|dx/dt| to the scale, so step sequences differ). Both must agree with the analytic
// orbit and with each other at the level of their errors.
TEST(Adaptive, CrossCheckBoostOdeintRKF78) {
  namespace odeint = boost::numeric::odeint;
  using S = std::array<double, 6>;
  const double rtol = 1e-12, atol = 1e-9, periods = 10.0;
  const double t_end = periods * kOrbit.period();
  Kepler sys;
  sys.mu = kOrbit.mu;
  const Vec6 x0 = kepler_state(0.0);
  S xs;
  for (int i = 0; i < 6; ++i) xs[static_cast<std::size_t>(i)] = x0[i];
  auto rhs = [&](const S& x, S& dx, double t) { sys.rhs(t, x.data(), dx.data(), {}); };
  const std::size_t n_odeint = odeint::integrate_adaptive(
      odeint::make_controlled<odeint::runge_kutta_fehlberg78<S>>(atol, rtol), rhs, xs, 0.0, t_end,
      10.0);

  EmbeddedStepper<Kepler, RKF78> st(uniform_tol(rtol, atol));
  PropagateOptions opt;
  opt.t_end = t_end;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  ASSERT_EQ(r.status, PropagationStatus::ok);

  const Vec6 xe = kepler_state(t_end);
  Vec6 xo;
  for (int i = 0; i < 6; ++i) xo[i] = xs[static_cast<std::size_t>(i)];
  const double e_ours = (r.x.head<3>() - xe.head<3>()).norm();
  const double e_odeint = (xo.head<3>() - xe.head<3>()).norm();
  const double diff = (r.x.head<3>() - xo.head<3>()).norm();
  std::printf("  10 periods: |ours − analytic| = %.3e m (%lld steps), |odeint − analytic| = %.3e m "
              "(%zu steps), |ours − odeint| = %.3e m\n",
              e_ours, static_cast<long long>(r.counters.steps), e_odeint, n_odeint, diff);
  const double scale = xe.head<3>().norm();
  EXPECT_LT(e_ours / scale, 1e-9);
  EXPECT_LT(e_odeint / scale, 1e-9);
  EXPECT_LT(diff, 2.0 * std::max(e_ours, e_odeint) + 1e-12 * scale);
}

TEST(Adaptive, CountersAreConsistent) {
  // RKF78: 13 RHS per accepted step (k1 reused from the previous step's end), 12 per rejection,
  // plus one k1 at the start.
  IntegratorCounters c;
  oscillator_error<RKF78>(1e-10, 3.0, &c);
  EXPECT_GT(c.steps, 0);
  EXPECT_EQ(c.rhs_evaluations, 1 + 13 * c.steps + 12 * c.rejected_steps);
}

TEST(Adaptive, StepUnderflowIsReported) {
  testsys::BlowUp sys;  // x = 1/(1 − t): singular at t = 1
  EmbeddedStepper<testsys::BlowUp, RKF45> st(uniform_tol(1e-10, 1e-10));
  Eigen::Matrix<double, 1, 1> x0;
  x0[0] = 1.0;
  PropagateOptions opt;
  opt.t_end = 2.0;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::step_underflow) << r.message;
  EXPECT_FALSE(r.success());
  EXPECT_GT(r.t, 0.999);
  EXPECT_LT(r.t, 1.0);
  EXPECT_FALSE(r.message.empty());
}

template <class St>
void check_nan(St& st) {
  testsys::NanAfter sys;  // x' = 1 while x ≤ 1, NaN beyond
  Eigen::Matrix<double, 1, 1> x0;
  x0[0] = 0.0;
  PropagateOptions opt;
  opt.t_end = 5.0;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::non_finite) << r.message;
  EXPECT_TRUE(std::isfinite(r.x[0]));  // the last good state is returned
  EXPECT_LE(r.x[0], 1.0 + 1e-9);
  EXPECT_LE(r.t, 1.0 + 1e-9);
}

TEST(Adaptive, NaNInRhsGivesNonFiniteStatus) {
  EmbeddedStepper<testsys::NanAfter, RKF78> a(uniform_tol(1e-10, 1e-10));
  check_nan(a);
  FixedStepper<testsys::NanAfter> b(0.3);
  check_nan(b);
}

TEST(Adaptive, NeverExceedsHmaxAndRespectsMaxStep) {
  Oscillator sys;
  StepControl ctl;
  ctl.max_step_s = 0.05;
  EmbeddedStepper<Oscillator, DOPRI87> st(uniform_tol(1e-6, 1e-6), ctl);
  Eigen::Vector2d x(1.0, 0.0), xn;
  st.reset(0.0, x, 0.0);
  double t = 0.0, h = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double h_max = (i % 3 == 0) ? 0.01 : 1.0;
    ASSERT_EQ(st.step(sys, {}, t, x, h_max, h, xn), StepStatus::ok);
    EXPECT_GT(h, 0.0);
    EXPECT_LE(h, std::min(h_max, 0.05));
    t += h;
    x = xn;
  }
  EXPECT_NEAR(x[0], std::cos(t), 1e-5);
}

}  // namespace
}  // namespace trajopt::integrators::rk
