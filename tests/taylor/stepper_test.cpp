// The TSI stepper against exact solutions: decay, harmonic oscillator, two-body Kepler over 100
// periods, order sweep, monotone convergence with tolerance, dense output, tape
// caching per mode, and the explicit failure on √0 at the expansion point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "taylor/test_systems.hpp"

namespace trajopt::taylor {
namespace {

using namespace trajopt::taylor::testing;
using integrators::StepControl;
using integrators::StepStatus;
using integrators::ToleranceSettings;

ToleranceSettings tolerances(double rtol, double atol) {
  ToleranceSettings t;
  t.rtol = rtol;
  t.atol_position_m = t.atol_velocity_mps = t.atol_mass_kg = t.atol_other = atol;
  return t;
}

// Integrates from t0 to t1 exactly (the last step clipped by h_max), as the driver will.
template <class Sys>
StepStatus integrate(TaylorStepper<Sys>& st, const Sys& sys, double t0, double t1,
                     typename TaylorStepper<Sys>::State& x) {
  const auto m = sys.initial_mode(t0, x.data());
  st.reset(t0, x, 0.0);
  double t = t0;
  typename TaylorStepper<Sys>::State xn = x;
  while (t < t1) {
    double h = 0;
    const StepStatus s = st.step(sys, m, t, x, t1 - t, h, xn);
    if (s != StepStatus::ok) return s;
    t = (t1 - t <= h) ? t1 : t + h;
    x = xn;
  }
  return StepStatus::ok;
}

TEST(TaylorStepper, ExponentialDecayMatchesExactSolution) {
  const Decay sys;
  for (const int order : {5, 10, 20, 30}) {
    TaylorStepper<Decay> st(tolerances(1e-14, 1e-300), {}, {.order = order});
    TaylorStepper<Decay>::State x;
    x << 2.0;
    ASSERT_EQ(integrate(st, sys, 0.0, 10.0, x), StepStatus::ok);
    const double exact = 2.0 * std::exp(-0.7 * 10.0);
    // Local errors ≤ tol add up over the steps (order 5 needs ~10⁴ of them); from order 10 on
    // the whole run stays at round-off level.
    const double bound = order < 10 ? 1e-14 * static_cast<double>(st.counters().steps) : 2e-14;
    EXPECT_NEAR(x[0], exact, bound * exact) << "order " << order;
    EXPECT_EQ(st.counters().steps, st.counters().rhs_evaluations);
  }
}

TEST(TaylorStepper, HarmonicOscillatorOverTenPeriods) {
  const Oscillator sys;
  TaylorStepper<Oscillator> st(tolerances(1e-14, 1e-16), {}, {.order = 20});
  TaylorStepper<Oscillator>::State x;
  x << 1.0, 0.0;
  const double T = 10 * std::numbers::pi;  // 10 periods of ω = 2
  ASSERT_EQ(integrate(st, sys, 0.0, T, x), StepStatus::ok);
  EXPECT_NEAR(x[0], 1.0, 1e-13);
  EXPECT_NEAR(x[1], 0.0, 1e-13);
  // Dense output inside the last step is the Taylor polynomial: exact to the same accuracy.
  const double t0 = st.last_step_start(), h = st.last_step_size();
  TaylorStepper<Oscillator>::State xd;
  for (const double f : {0.0, 0.25, 0.5, 0.9}) {
    const double t = t0 + f * h;
    st.dense(t, xd);
    EXPECT_NEAR(xd[0], std::cos(2 * t), 1e-13) << f;
    EXPECT_NEAR(xd[1], -2 * std::sin(2 * t), 1e-13) << f;
    TaylorStepper<Oscillator>::State xs;
    ASSERT_EQ(st.state_at(sys, {}, t, xs), StepStatus::ok);
    EXPECT_EQ(xs, xd);
  }
}

struct KeplerResult {
  double pos_err, vel_err, energy_err;
  std::int64_t steps;
};

// 3-D inclined ellipse, e = 0.2, μ = a = 1: relative errors vs the analytic solution.
template <class Sys = Kepler>
KeplerResult kepler_run(int order, double tol, double periods, StepSizeRule rule = StepSizeRule::jorba_zou,
                        bool compensated = true) {
  const KeplerOrbit orbit;
  const Sys sys;
  TaylorStepper<Sys> st(tolerances(tol, 0.0), {}, {.order = order, .rule = rule, .compensated_summation = compensated});
  typename TaylorStepper<Sys>::State x;
  const auto s0 = orbit.state(0);
  for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
  const double T = static_cast<double>(periods * orbit.period());
  EXPECT_EQ(integrate(st, sys, 0.0, T, x), StepStatus::ok);
  const auto s1 = orbit.state(T);
  long double dp = 0, dv = 0, r = 0, v = 0;
  for (int i = 0; i < 3; ++i) {
    dp += std::pow(x[i] - s1[static_cast<std::size_t>(i)], 2);
    dv += std::pow(x[i + 3] - s1[static_cast<std::size_t>(i + 3)], 2);
    r += std::pow(s1[static_cast<std::size_t>(i)], 2);
    v += std::pow(s1[static_cast<std::size_t>(i + 3)], 2);
  }
  const long double rr = std::sqrt(static_cast<long double>(x[0]) * x[0] + static_cast<long double>(x[1]) * x[1] +
                                   static_cast<long double>(x[2]) * x[2]);
  const long double vv = static_cast<long double>(x[3]) * x[3] + static_cast<long double>(x[4]) * x[4] +
                         static_cast<long double>(x[5]) * x[5];
  const long double E = vv / 2 - orbit.mu / rr;
  return {static_cast<double>(std::sqrt(dp / r)), static_cast<double>(std::sqrt(dv / v)),
          static_cast<double>(std::fabs((E - orbit.energy()) / orbit.energy())), st.counters().steps};
}

TEST(TaylorStepper, KeplerHundredPeriodsToOneInTenToTheTwelve) {
  // Energy and the analytic Kepler solution < 1e-12 relative after 100 periods,
  // order 20–25, tolerance 1e-15.
  for (const int order : {20, 25}) {
    const KeplerResult r = kepler_run(order, 1e-15, 100);
    EXPECT_LT(r.pos_err, 1e-12) << "order " << order;
    EXPECT_LT(r.vel_err, 1e-12) << "order " << order;
    EXPECT_LT(r.energy_err, 1e-12) << "order " << order;
    RecordProperty("steps_order_" + std::to_string(order), static_cast<int>(r.steps));
  }
}

TEST(TaylorStepper, KeplerWrittenWithSqrtGivesTheSameOrbit) {
  const KeplerResult r = kepler_run<KeplerSqrt>(20, 1e-15, 100);
  EXPECT_LT(r.pos_err, 1e-12);
  EXPECT_LT(r.energy_err, 1e-12);
}

TEST(TaylorStepper, KeplerOrderSweepIsAccurateAtEveryOrder) {
  // up to the largest order a scenario accepts (100; TaylorOptions::max_order)
  for (const int order : {10, 15, 20, 25, 30, 40, 60, 80, 100}) {
    const KeplerResult r = kepler_run(order, 1e-14, 10);
    EXPECT_LT(r.pos_err, 1e-11) << "order " << order;
    EXPECT_LT(r.energy_err, 1e-12) << "order " << order;
  }
}

TEST(TaylorStepper, ScottMartiniRuleIsAlsoAccurate) {
  for (const int order : {15, 20, 25}) {
    const KeplerResult r = kepler_run(order, 1e-14, 10, StepSizeRule::scott_martini);
    EXPECT_LT(r.pos_err, 1e-11) << "order " << order;
  }
}

TEST(TaylorStepper, ErrorDecreasesMonotonicallyWithTolerance) {
  // Above the round-off floor (~1e-13 after 10 periods): tighter tolerance, smaller error; at a
  // fixed order also more steps (with auto order the order grows instead).
  for (const int order : {0 /* auto */, 12, 20}) {
    double prev = 1.0;
    std::int64_t prev_steps = 0;
    for (const double tol : {1e-6, 1e-8, 1e-10, 1e-12}) {
      const KeplerResult r = kepler_run(order, tol, 10);
      EXPECT_LT(r.pos_err, prev) << "order " << order << " tol " << tol;
      if (order > 0) {
        EXPECT_GT(r.steps, prev_steps) << "order " << order << " tol " << tol;
      }
      EXPECT_LT(r.pos_err, 1e3 * tol) << "order " << order << " tol " << tol;  // error tracks the tolerance
      prev = r.pos_err;
      prev_steps = r.steps;
    }
  }
}

// The a-posteriori defect check (TaylorOptions::step_check): about t = 0, sin(t²) has X(11) =
// X(12) = 0, so at order 12 the a-priori rule takes [0, 2] in one step whose true error is the
// dropped t¹⁴/7! ≈ 3.3 (and more). The defect p'(h) − f(h, p(h)) sees it, the step is retaken
// shorter from the same expansion, and the result meets the tolerance.
TEST(TaylorStepper, DefectCheckRejectsAStepTheCoefficientsCannotSee) {
  const SineOfSquare sys;
  const double t1 = 2.0, exact = std::sin(t1 * t1);
  TaylorStepper<SineOfSquare>::State x;
  {
    TaylorStepper<SineOfSquare> st(tolerances(1e-12, 1e-12), {}, {.order = 12});
    x << 0.0;
    ASSERT_EQ(integrate(st, sys, 0.0, t1, x), StepStatus::ok);
    EXPECT_EQ(st.counters().steps, 1);
    EXPECT_GT(std::abs(x[0] - exact), 0.1);  // the blind step
    std::printf("a-priori only: 1 step, error %.2e\n", std::abs(x[0] - exact));
  }
  TaylorStepper<SineOfSquare> st(tolerances(1e-12, 1e-12), {}, {.order = 12, .step_check = StepCheck::defect});
  x << 0.0;
  ASSERT_EQ(integrate(st, sys, 0.0, t1, x), StepStatus::ok);
  EXPECT_GE(st.counters().rejected_steps, 1);
  EXPECT_GT(st.counters().steps, 1);
  // local errors ≤ tol ≈ 1e-12 per step (|x| ≤ 1), a few dozen steps
  EXPECT_NEAR(x[0], exact, 1e-12 * static_cast<double>(st.counters().steps)) << st.counters().steps << " steps";
  // one expansion and one double RHS call (the defect) per attempt
  EXPECT_EQ(st.counters().rhs_evaluations, 2 * st.counters().steps + st.counters().rejected_steps);
  std::printf("defect check: %lld steps, %lld rejected, error %.2e\n", static_cast<long long>(st.counters().steps),
              static_cast<long long>(st.counters().rejected_steps), std::abs(x[0] - exact));
}

// Where the coefficients do show the limit, the check accepts every step and changes nothing.
TEST(TaylorStepper, DefectCheckAcceptsTheStepsOfASmoothOrbit) {
  const Kepler sys;
  const KeplerOrbit orbit;  // e = 0.2, inclined
  auto run = [&](StepCheck check, TaylorStepper<Kepler>::State& x) {
    TaylorStepper<Kepler> st(tolerances(1e-12, 0.0), {}, {.order = 20, .step_check = check});
    const auto s0 = orbit.state(0);
    for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
    EXPECT_EQ(integrate(st, sys, 0.0, static_cast<double>(10 * orbit.period()), x), StepStatus::ok);
    return st.counters();
  };
  TaylorStepper<Kepler>::State a, b;
  const auto ca = run(StepCheck::none, a), cb = run(StepCheck::defect, b);
  EXPECT_EQ(cb.rejected_steps, 0);
  EXPECT_EQ(cb.steps, ca.steps);
  EXPECT_EQ(a, b);  // bit for bit: the check only reads
}

TEST(TaylorStepper, TheOrderAskedForIsTheOrderUsed) {
  for (const int order : {1, 40, 60, 61, 100}) {
    const TaylorStepper<Kepler> st(tolerances(1e-12, 0.0), {}, {.order = order});
    EXPECT_EQ(st.order(), order);
  }
}

TEST(TaylorStepper, AutoOrderFollowsJorbaZou) {
  EXPECT_EQ(auto_order(1e-16), 20);  // ceil(18.42) + 1
  EXPECT_EQ(auto_order(1e-10), 13);  // ceil(11.51) + 1
  TaylorStepper<Kepler> st(tolerances(1e-15, 0.0), {}, {.order = 0});
  EXPECT_EQ(st.order(), auto_order(1e-15));
}

TEST(TaylorStepper, LowOrdersConverge) {
  // Order 1 is the explicit Euler method with a Taylor step-size rule: still convergent.
  const Decay sys;
  double prev = 1.0;
  for (const double tol : {1e-3, 1e-4, 1e-5}) {
    TaylorStepper<Decay> st(tolerances(tol, 1e-300), {}, {.order = 1});
    TaylorStepper<Decay>::State x;
    x << 1.0;
    ASSERT_EQ(integrate(st, sys, 0.0, 2.0, x), StepStatus::ok);
    const double err = std::abs(x[0] - std::exp(-1.4));
    EXPECT_LT(err, prev);
    prev = err;
  }
  EXPECT_LT(prev, 1e-3);
}

TEST(TaylorStepper, NeverExceedsHmaxAndReusesTheExpansionWhenRestepped) {
  const Kepler sys;
  TaylorStepper<Kepler> st(tolerances(1e-12, 0.0), {}, {.order = 20});
  TaylorStepper<Kepler>::State x = TaylorStepper<Kepler>::State::Zero(), xn = x;
  const auto s0 = KeplerOrbit{}.state(0);
  for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
  st.reset(0, x, 0);
  double h = 0;
  ASSERT_EQ(st.step(sys, {}, 0.0, x, 100.0, h, xn), StepStatus::ok);
  const double h_free = h;
  EXPECT_GT(h_free, 0.01);
  EXPECT_LT(h_free, 100.0);
  TaylorStepper<Kepler>::State x_half;
  ASSERT_EQ(st.step(sys, {}, 0.0, x, 0.5 * h_free, h, x_half), StepStatus::ok);
  EXPECT_EQ(h, 0.5 * h_free);
  EXPECT_EQ(st.counters().rhs_evaluations, 1);  // same (t, x, mode): no new expansion
  EXPECT_EQ(st.counters().steps, 2);
  // The shortened step is the same polynomial evaluated earlier.
  TaylorStepper<Kepler>::State xd;
  st.dense(0.5 * h_free, xd);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(x_half[i], xd[i], 1e-15);
}

TEST(TaylorStepper, SwitchingFunctionPolynomialMatchesTheState) {
  const Decay sys;
  TaylorStepper<Decay> st(tolerances(1e-14, 1e-300), {}, {.order = 20});
  TaylorStepper<Decay>::State x = TaylorStepper<Decay>::State::Zero(), xn = x;
  x << 1.0;
  st.reset(0, x, 0);
  double h = 0;
  ASSERT_EQ(st.step(sys, {}, 0.0, x, 10.0, h, xn), StepStatus::ok);
  for (const double f : {0.0, 0.3, 1.0}) {
    const double t = f * h;
    EXPECT_NEAR(st.switching_at(0, t), std::exp(-0.7 * t) - 0.5, 1e-14) << f;
  }
}

// A two-mode system: x' = a_m x with a_0 = −1, a_1 = +0.5.
struct TwoModes : SmoothSystem<TwoModes> {
  struct Mode {
    int which = 0;
  };
  static constexpr int N = 1;
  static constexpr std::array<ode::StateKind, 1> state_kinds{ode::StateKind::other};
  Mode initial_mode(double, const double*) const { return {}; }
  int num_switches(const Mode&) const { return 0; }
  template <class S> void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode& m) const { dx[0] = (m.which == 0 ? -1.0 : 0.5) * x[0]; }
};

TEST(TaylorStepper, TapesAreRecordedOncePerMode) {
  const TwoModes sys;
  TaylorStepper<TwoModes> st(tolerances(1e-13, 1e-300), {}, {.order = 15});
  TaylorStepper<TwoModes>::State x = TaylorStepper<TwoModes>::State::Zero(), xn = x;
  x << 1.0;
  double t = 0, h = 0;
  for (int i = 0; i < 50; ++i) {
    const TwoModes::Mode m{(i / 10) % 2};
    ASSERT_EQ(st.step(sys, m, t, x, 0.05, h, xn), StepStatus::ok);
    t += h;
    x = xn;
  }
  EXPECT_EQ(st.taylor_system().num_recordings(), 2u);
  // 30 steps in mode 0, 20 in mode 1 of 0.05 each: x = exp(−1.5 + 0.5).
  EXPECT_NEAR(x[0], std::exp(-1.5 + 0.5), 1e-13);
}

// v' = 1 − 0.1|v|v from rest, with |v| = √(v·v): at v = 0 exactly, v·v has a double zero and the
// engine expands √ one-sidedly (taylor_tape.hpp) — no start-up step.
struct RestStart : SmoothSystem<RestStart> {
  static constexpr int N = 2;
  static constexpr std::array<ode::StateKind, 2> state_kinds{ode::StateKind::position, ode::StateKind::velocity};
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[1];
    dx[1] = 1.0 - 0.1 * sm::sqrt(x[1] * x[1]) * x[1];  // thrust minus drag ∝ |v| v
  }
};

// x' = √t from t = 0: √ of an odd-order zero, no series at all (the last-resort RK4 path).
struct SqrtTime : SmoothSystem<SqrtTime> {
  static constexpr int N = 1;
  static constexpr std::array<ode::StateKind, 1> state_kinds{ode::StateKind::position};
  template <class S> void rhs(const S& t, const S*, S* dx, const Mode&) const { dx[0] = sm::sqrt(t); }
};

TEST(TaylorStepper, SqrtOfAnOddOrderZeroIsReportedNotNaN) {
  const SqrtTime sys;
  TaylorStepper<SqrtTime> st(tolerances(1e-12, 1e-12), {}, {.order = 20, .startup_step_s = 0.0});
  TaylorStepper<SqrtTime>::State x = TaylorStepper<SqrtTime>::State::Zero(), xn = x;
  double h = 1;
  EXPECT_EQ(st.step(sys, {}, 0.0, x, 1.0, h, xn), StepStatus::non_finite);
  EXPECT_EQ(h, 0.0);
  EXPECT_EQ(st.last_taylor_status(), TaylorStatus::zero_sqrt);
  ASSERT_GE(st.last_failed_node(), 0);
  EXPECT_EQ(st.last_expansion()->tape().nodes()[static_cast<std::size_t>(st.last_failed_node())].op, Op::sqrt);
}

TEST(TaylorStepper, LastResortRk4StartUpWhereNoSeriesExists) {
  // x = (2/3) t^{3/2}; the RK4 step over [0, 1e-3] is only O(h^{3/2}) accurate on √t:
  // Simpson's rule error (2/3 − (4/√2 + 1)/6) h^{3/2} = 9.0e-7 for h = 1e-3; TSI is exact after.
  const SqrtTime sys;
  TaylorStepper<SqrtTime> st(tolerances(1e-14, 1e-14), {}, {.order = 20});
  TaylorStepper<SqrtTime>::State x = TaylorStepper<SqrtTime>::State::Zero();
  ASSERT_EQ(integrate(st, sys, 0.0, 1.0, x), StepStatus::ok);
  EXPECT_EQ(st.startup_steps(), 1);
  EXPECT_NEAR(x[0], 2.0 / 3.0, 9.1e-7);
  EXPECT_GT(std::fabs(x[0] - 2.0 / 3.0), 8.9e-7);  // it is the start-up step's error, nothing else
}

TEST(TaylorStepper, StartFromRestIsExactWithTheOneSidedSeries) {
  // v = √10 tanh(t/√10) = t − t³/30 + t⁵/750 − 17 t⁷/315000 + …, x = 10 ln cosh(t/√10).
  const RestStart sys;
  for (const int order : {10, 20, 30}) {
    TaylorStepper<RestStart> st(tolerances(1e-14, 1e-14), {}, {.order = order});
    TaylorStepper<RestStart>::State x = TaylorStepper<RestStart>::State::Zero(), xn = x;
    double h = 0;
    ASSERT_EQ(st.step(sys, {}, 0.0, x, 1e9, h, xn), StepStatus::ok);
    EXPECT_EQ(st.startup_steps(), 0);
    EXPECT_GT(st.last_expansion()->last_sweeps(), 1);
    EXPECT_EQ(st.last_expansion()->num_lagged(), 1);
    const int sweeps0 = st.last_expansion()->last_sweeps();
    EXPECT_LE(sweeps0, order / 2 + 2);  // two more exact orders per sweep
    const double* v = st.last_expansion()->state_series(1);
    EXPECT_EQ(v[0], 0.0);
    EXPECT_NEAR(v[1], 1.0, 1e-16);
    EXPECT_NEAR(v[2], 0.0, 1e-16);
    EXPECT_NEAR(v[3], -1.0 / 30.0, 1e-17);
    EXPECT_NEAR(v[5], 1.0 / 750.0, 1e-18);
    EXPECT_NEAR(v[7], -17.0 / 315000.0, 1e-19);
    // The first step is limited by the tolerance and the radius of tanh(t/√10) (π√10/2 ≈ 5 s),
    // not by the kink at 0: it is as long as the next step from the regular point t = h.
    const double h0 = h;
    const TaylorStepper<RestStart>::State x1 = xn;
    ASSERT_EQ(st.step(sys, {}, h0, x1, 1e9, h, xn), StepStatus::ok);
    EXPECT_GT(h0, 0.7 * h) << order;
    std::printf("  order %d: first step %.4g s, second %.4g s, sweeps at t = 0: %d\n", order, h0, h, sweeps0);
    x = TaylorStepper<RestStart>::State::Zero();
    ASSERT_EQ(integrate(st, sys, 0.0, 5.0, x), StepStatus::ok);
    EXPECT_EQ(st.startup_steps(), 0);
    const double s10 = std::sqrt(10.0);
    EXPECT_NEAR(x[1], s10 * std::tanh(5.0 / s10), 1e-13) << order;
    EXPECT_NEAR(x[0], 10.0 * std::log(std::cosh(5.0 / s10)), 1e-13) << order;
    RecordProperty("steps_order_" + std::to_string(order), static_cast<int>(st.counters().steps));
  }
}


// ---------------------------------------------------------------------------------------------
// Step-size rules pinned to their formulas on systems whose Taylor coefficients are closed-form.
// Expected values are computed here from those coefficients (long double), never from the tape:
//   Jorba & Zou (2005, §3.3):  h = safety · min_b min( (tol_b/|X_b(K−1)|)^{1/(K−1)}, (tol_b/|X_b(K)|)^{1/K} )
//   Scott & Martini (VandenBroeck eq. 6.1, docs/model.md §14): per block the
//     root of |X_b(K−1)| h^{K−1} + |X_b(K)| h^K = tol_b (fixed point of (6.1)), h = safety · min_b.
//   tol_b = atol_b + rtol·‖x_b‖∞ (a zero coefficient sets no limit).
// Catches: a wrong exponent (1/K for K−1 or the reverse), the wrong coefficient pair (K−2, K−1),
// a block's tolerance taken from the wrong atol field or without rtol·‖x‖, the safety factor not
// applied, the two rules swapped.

// x' = x², x(0) = x0: x = x0/(1 − x0 t), X(k) = x0^{k+1}. State kind mass (atol_mass_kg).
struct SquareGrowth : SmoothSystem<SquareGrowth> {
  static constexpr int N = 1;
  static constexpr std::array<ode::StateKind, 1> state_kinds{ode::StateKind::mass};
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const { dx[0] = x[0] * x[0]; }
};

// X(k) of the decay x' = −λx from x0: x0 (−λ)^k / k!.
long double decay_coefficient(long double x0, long double lambda, int k) {
  long double c = x0;
  for (int j = 1; j <= k; ++j) c *= -lambda / j;
  return c;
}

// (tol/|X(K−1)|)^{1/(K−1)} and (tol/|X(K)|)^{1/K}, zero coefficients skipped (K = 1: the last only).
long double jorba_zou_unsafe(long double tol, long double xk1, long double xk, int K) {
  long double h = std::numeric_limits<long double>::infinity();
  if (K >= 2 && xk1 != 0) h = std::min(h, std::pow(tol / std::fabs(xk1), 1.0L / (K - 1)));
  if (xk != 0) h = std::min(h, std::pow(tol / std::fabs(xk), 1.0L / K));
  return h;
}

// Root of a h^{K−1} + b h^K = tol (a, b ≥ 0, not both 0) by bisection (the left side increases).
long double scott_martini_root(long double tol, long double a, long double b, int K) {
  long double lo = 0, hi = 1;
  auto g = [&](long double h) { return a * std::pow(h, K - 1) + b * std::pow(h, K) - tol; };
  while (g(hi) < 0) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const long double mid = 0.5L * (lo + hi);
    (g(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5L * (lo + hi);
}

// First step from t = 0 with h_max = 1e9 (the rule alone).
template <class Sys>
double first_step(TaylorStepper<Sys>& st, const Sys& sys, const typename TaylorStepper<Sys>::State& x0,
                  StepStatus* status = nullptr, double h_max = 1e9) {
  typename TaylorStepper<Sys>::State xn;
  st.reset(0.0, x0, 0.0);
  double h = 0.0;
  const StepStatus s = st.step(sys, sys.initial_mode(0.0, x0.data()), 0.0, x0, h_max, h, xn);
  if (status != nullptr) *status = s;
  else EXPECT_EQ(s, StepStatus::ok);
  return h;
}

TEST(TaylorStepRule, JorbaZouOnDecayMatchesTheFormula) {
  const Decay sys;  // λ = 0.7, state kind other
  const long double x0 = 2.0L, lambda = 0.7L;
  for (const int K : {1, 2, 3, 5, 8, 12, 20, 30}) {
    for (const double rtol : {1e-6, 1e-12}) {
      ToleranceSettings tol = tolerances(rtol, 1.0);
      tol.atol_other = 1e-13;  // the block's own field; all others 1.0 (a wrong mapping shows)
      TaylorStepper<Decay> st(tol, {}, {.order = K});
      TaylorStepper<Decay>::State x;
      x << static_cast<double>(x0);
      const double h = first_step(st, sys, x);
      const long double tol_b = 1e-13L + static_cast<long double>(rtol) * x0;
      const double expected = static_cast<double>(
          0.9L * jorba_zou_unsafe(tol_b, decay_coefficient(x0, lambda, K - 1), decay_coefficient(x0, lambda, K), K));
      EXPECT_NEAR(h, expected, 1e-12 * expected) << "K " << K << " rtol " << rtol;
    }
  }
}

TEST(TaylorStepRule, JorbaZouAndScottMartiniOnSquareGrowth) {
  const SquareGrowth sys;
  const long double x0 = 0.5L;
  for (const int K : {2, 4, 10, 20, 25}) {
    ToleranceSettings tol = tolerances(1e-12, 1.0);
    tol.atol_mass_kg = 1e-14;
    const long double tol_b = 1e-14L + 1e-12L * x0;
    const long double a = std::pow(x0, K), b = std::pow(x0, K + 1);  // X(K−1), X(K)
    TaylorStepper<SquareGrowth>::State x;
    x << static_cast<double>(x0);

    TaylorStepper<SquareGrowth> jz(tol, {}, {.order = K, .rule = StepSizeRule::jorba_zou});
    const double h_jz = first_step(jz, sys, x);
    const double e_jz = static_cast<double>(0.9L * jorba_zou_unsafe(tol_b, a, b, K));
    EXPECT_NEAR(h_jz, e_jz, 1e-12 * e_jz) << "K " << K;

    TaylorStepper<SquareGrowth> sm(tol, {}, {.order = K, .rule = StepSizeRule::scott_martini});
    const double h_sm = first_step(sm, sys, x);
    const long double root = scott_martini_root(tol_b, a, b, K);
    const double e_sm = static_cast<double>(0.9L * root);
    // The rule stops its fixed-point iteration at a relative change < 1e-6 (VandenBroeck §6.2.1); the
    // map's contraction factor there is c = (1/(K−1))·b h/(a + b h), so the iterate is within
    // c/(1−c)·1e-6 of the root.
    const long double c = (b * root / (a + b * root)) / (K - 1);
    const double bound = static_cast<double>(2.0L * c / (1 - c) * 1e-6L) + 1e-13;
    EXPECT_NEAR(h_sm, e_sm, bound * e_sm) << "K " << K;
    // From K = 4 on the two rules differ here by far more than that (the h|X(K)| term; at K = 2
    // h·x0 ≈ 1e-12 makes them equal): a swapped rule fails.
    if (K >= 4) {
      EXPECT_GT(std::abs(h_jz - h_sm), 20.0 * bound * e_sm) << "K " << K;
      EXPECT_LT(h_sm, h_jz) << "K " << K;
    }
    std::printf("  x'=x², K %2d: JZ h = %.12g (formula %.12g), SM h = %.12g (root·0.9 %.12g, bound %.1e)\n", K,
                h_jz, e_jz, h_sm, e_sm, bound);
  }
}

// Oscillator x'' = −ω²x (ω = 2) from (1, 0): x = cos 2t, v = −2 sin 2t, so
//   X_x(2j) = (−1)^j 2^{2j}/(2j)!, X_x(odd) = 0;  X_v(2j+1) = −2 (−1)^j 2^{2j+1}/(2j+1)!, X_v(even) = 0.
// Position and velocity are separate blocks with their own atol (rtol = 0), and at every order
// exactly one of X(K−1), X(K) of each block is 0: which block limits the step depends on the two
// atols. Catches position/velocity atols swapped, one block dropped, zeros not skipped.
long double osc_x_coefficient(int k) {
  if (k % 2 != 0) return 0;
  long double c = 1;
  for (int j = 1; j <= k; ++j) c *= 2.0L / j;
  return (k / 2) % 2 == 0 ? c : -c;
}
long double osc_v_coefficient(int k) {  // v = x': X_v(k) = (k+1) X_x(k+1)
  return (k + 1) * osc_x_coefficient(k + 1);
}

TEST(TaylorStepRule, BothRulesPerBlockOnTheOscillator) {
  const Oscillator sys;  // ω = 2
  TaylorStepper<Oscillator>::State x0;
  x0 << 1.0, 0.0;
  for (const int K : {5, 10, 11, 20}) {
    for (const double atol_v : {1e-16, 1e-10, 1e-4}) {
      ToleranceSettings tol = tolerances(0.0, 1.0);
      tol.atol_position_m = 1e-10;
      tol.atol_velocity_mps = atol_v;
      const long double ax[2] = {osc_x_coefficient(K - 1), osc_x_coefficient(K)};
      const long double av[2] = {osc_v_coefficient(K - 1), osc_v_coefficient(K)};
      // Jorba–Zou
      const long double jz = std::min(jorba_zou_unsafe(1e-10L, ax[0], ax[1], K),
                                      jorba_zou_unsafe(static_cast<long double>(atol_v), av[0], av[1], K));
      TaylorStepper<Oscillator> st_jz(tol, {}, {.order = K});
      const double h_jz = first_step(st_jz, sys, x0);
      EXPECT_NEAR(h_jz, static_cast<double>(0.9L * jz), 1e-12 * h_jz) << "K " << K << " atol_v " << atol_v;
      // Scott–Martini: with one coefficient 0 the root is closed-form.
      const auto sm_root = [K](long double t, const long double* c) {
        return c[0] != 0 ? std::pow(t / std::fabs(c[0]), 1.0L / (K - 1)) : std::pow(t / std::fabs(c[1]), 1.0L / K);
      };
      const long double sm = std::min(sm_root(1e-10L, ax), sm_root(static_cast<long double>(atol_v), av));
      TaylorStepper<Oscillator> st_sm(tol, {}, {.order = K, .rule = StepSizeRule::scott_martini});
      const double h_sm = first_step(st_sm, sys, x0);
      EXPECT_NEAR(h_sm, static_cast<double>(0.9L * sm), 1e-9 * h_sm) << "K " << K << " atol_v " << atol_v;
    }
  }
}

// StepControl::safety scales the rule's step (0.5 → half of the 0.9-less formula).
TEST(TaylorStepRule, SafetyFactorScalesTheStep) {
  const Decay sys;
  TaylorStepper<Decay>::State x;
  x << 2.0;
  StepControl ctl;
  ctl.safety = 0.5;
  TaylorStepper<Decay> st(tolerances(1e-10, 0.0), ctl, {.order = 15});
  const double h = first_step(st, sys, x);
  const double expected = static_cast<double>(
      0.5L * jorba_zou_unsafe(1e-10L * 2, decay_coefficient(2, 0.7L, 14), decay_coefficient(2, 0.7L, 15), 15));
  EXPECT_NEAR(h, expected, 1e-12 * expected);
}

// StepControl::max_step_s / min_step_s (taylor_stepper.hpp step()): h = min(rule, h_max, max_step_s);
// a rule step below min_step_s fails with step_underflow unless h_max itself is that short (a
// step landing on a close event). h_rule ≈ 0.87 s (order 20, rtol 1e-12, Decay from 2).
TEST(TaylorStepRule, MinAndMaxStepLimits) {
  const Decay sys;
  TaylorStepper<Decay>::State x;
  x << 2.0;
  const ToleranceSettings tol = tolerances(1e-12, 0.0);
  const double h_rule = static_cast<double>(
      0.9L * jorba_zou_unsafe(1e-12L * 2, decay_coefficient(2, 0.7L, 19), decay_coefficient(2, 0.7L, 20), 20));
  {
    TaylorStepper<Decay> st(tol, {}, {.order = 20});
    EXPECT_NEAR(first_step(st, sys, x), h_rule, 1e-12 * h_rule);
  }
  {  // the cap binds
    StepControl ctl;
    ctl.max_step_s = 0.5 * h_rule;
    TaylorStepper<Decay> st(tol, ctl, {.order = 20});
    EXPECT_EQ(first_step(st, sys, x), ctl.max_step_s);
    // and keeps binding over a propagation: every step ≤ max_step_s, the end time hit exactly
    st.reset(0.0, x, 0.0);
    TaylorStepper<Decay>::State xi = x, xn;
    double t = 0.0;
    int steps = 0;
    while (t < 10.0) {
      double h = 0.0;
      ASSERT_EQ(st.step(sys, {}, t, xi, 10.0 - t, h, xn), StepStatus::ok);
      EXPECT_LE(h, ctl.max_step_s);
      t = (10.0 - t <= h) ? 10.0 : t + h;
      xi = xn;
      ++steps;
    }
    EXPECT_GE(steps, static_cast<int>(10.0 / ctl.max_step_s));
    EXPECT_NEAR(xi[0], 2.0 * std::exp(-7.0), 1e-13);
  }
  {  // a cap above the rule does nothing
    StepControl ctl;
    ctl.max_step_s = 2.0 * h_rule;
    TaylorStepper<Decay> st(tol, ctl, {.order = 20});
    EXPECT_NEAR(first_step(st, sys, x), h_rule, 1e-12 * h_rule);
  }
  {  // min step below the rule: fine
    StepControl ctl;
    ctl.min_step_s = 0.5 * h_rule;
    TaylorStepper<Decay> st(tol, ctl, {.order = 20});
    EXPECT_NEAR(first_step(st, sys, x), h_rule, 1e-12 * h_rule);
  }
  {  // min step above the rule: underflow, nothing taken; but a short h_max (event) is allowed
    StepControl ctl;
    ctl.min_step_s = 2.0 * h_rule;
    TaylorStepper<Decay> st(tol, ctl, {.order = 20});
    StepStatus s = StepStatus::ok;
    EXPECT_EQ(first_step(st, sys, x, &s), 0.0);
    EXPECT_EQ(s, StepStatus::step_underflow);
    EXPECT_EQ(st.counters().steps, 0);
    const double h_event = 0.1 * h_rule;
    EXPECT_EQ(first_step(st, sys, x, &s, h_event), h_event);
    EXPECT_EQ(s, StepStatus::ok);
    // through the driver
    TaylorStepper<Decay> st2(tol, ctl, {.order = 20});
    integrators::PropagateOptions opt;
    opt.t_end = 10.0;
    const auto r = integrators::propagate(sys, st2, 0.0, x, opt);
    EXPECT_EQ(r.status, integrators::PropagationStatus::step_underflow) << r.message;
  }
}

// ---------------------------------------------------------------------------------------------
// Convergence order of TSI for every order 1…12 with a fixed step (h_max = h, the rule switched
// off by an atol of 1e250): the oscillator ω = 2 over T = 8 s from (1, 0). One step is the
// degree-K truncation of exp(iωh), local error (ωh)^{K+1}/(K+1)!, so the global error is
// ≈ T ω (ωh)^K/(K+1)!: halving h divides it by 2^K. The step h(K) is the largest power of two
// ≤ 0.5 s with that estimate ≥ ~1e-7 (asymptotic range, errors ≥ 6e-13 ≫ round-off ~1e-15).
// Observed order log2(e(h)/e(h/2)) must be within ±0.3 of K. Catches a wrong coefficient of any
// order ≤ K (the order drops to that index) and an order parameter off by one.
TEST(TaylorConvergence, FixedStepOrderIsKForOrdersOneToTwelve) {
  const Oscillator sys;  // ω = 2
  const double T = 8.0;
  const double h1[13] = {0, 0x1p-10, 0x1p-10, 0x1p-8, 0x1p-6, 0x1p-4, 0x1p-3,
                         0x1p-3, 0x1p-2, 0x1p-2, 0x1p-1, 0x1p-1, 0x1p-1};
  auto run = [&](int K, double h) {
    TaylorStepper<Oscillator> st(tolerances(0.0, 1e250), {}, {.order = K});
    TaylorStepper<Oscillator>::State x, xn;
    x << 1.0, 0.0;
    st.reset(0.0, x, 0.0);
    const auto n = static_cast<int>(std::lround(T / h));
    double t = 0.0;
    for (int i = 0; i < n; ++i) {
      double taken = 0.0;
      EXPECT_EQ(st.step(sys, {}, t, x, h, taken, xn), StepStatus::ok);
      EXPECT_EQ(taken, h);  // t = i·h is exact, so the step is never shortened
      t += taken;
      x = xn;
    }
    EXPECT_EQ(t, T);
    return std::hypot(x[0] - std::cos(2.0 * T), (x[1] + 2.0 * std::sin(2.0 * T)) / 2.0);
  };
  for (int K = 1; K <= 12; ++K) {
    const double e1 = run(K, h1[K]), e2 = run(K, 0.5 * h1[K]);
    const double p = std::log2(e1 / e2);
    std::printf("  order %2d: h = %-10g err %.3e, h/2: %.3e, observed order %.3f\n", K, h1[K], e1, e2, p);
    EXPECT_GT(e2, 1e-13) << "order " << K << ": too close to round-off to measure";
    EXPECT_NEAR(p, K, 0.3) << "order " << K;
  }
}

}  // namespace
}  // namespace trajopt::taylor
