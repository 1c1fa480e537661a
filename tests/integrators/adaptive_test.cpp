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

// RKF7(8) at 1e-13 keeps the position within 1e-6 relative after 100 periods.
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


// ---------------------------------------------------------------------------------------------
// Per-block absolute tolerances (docs/model.md §14: |e_i| ≤ atol_i + rtol·max(|x_i|, |x_new_i|), atol_i by
// the block of component i). An 8-state system in the ascent's layout (r: 0–2, v: 3–5, m: 6) plus
// one `other` component (7): only component D moves,
//   x_D' = −λ x_D + A ω cos ωt,   x_D(0) = 0,
//   x_D(t) = A ω (λ cos ωt + ω sin ωt − λ e^{−λt}) / (λ² + ω²),
// all others have x' = 0, so their error estimate is exactly 0. With rtol = 0 the step sequence
// is then a function of atol of D's block alone: changing that atol must change the step count
// (by ≈ (ratio)^{1/(q+1)}, q = order of the embedded estimate) and the error, changing any other
// block's atol must change nothing at all (bit-identical run).
// Catches: a block mapped to the wrong atol field (e.g. mass → atol_other, or position and
// velocity swapped) — then tightening the driven block's atol does nothing, or tightening another
// block's atol changes the run.
template <int D>
struct OneDrivenBlock {
  static constexpr int N = 8;
  static constexpr int max_switches = 0;
  static constexpr std::array<ode::StateKind, N> state_kinds{
      ode::StateKind::position, ode::StateKind::position, ode::StateKind::position,
      ode::StateKind::velocity, ode::StateKind::velocity, ode::StateKind::velocity,
      ode::StateKind::mass,     ode::StateKind::other};
  using Mode = testsys::NoMode;
  double lambda = 1.0, omega = 3.0, amplitude = 50.0;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S& t, const S* x, S* dx, const Mode&) const {
    using std::cos;
    for (int i = 0; i < N; ++i) dx[i] = S(0.0);
    dx[D] = -lambda * x[D] + amplitude * omega * cos(omega * t);
  }
  double exact(double t) const {
    const double l = lambda, w = omega;
    return amplitude * w * (l * std::cos(w * t) + w * std::sin(w * t) - l * std::exp(-l * t)) /
           (l * l + w * w);
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

enum class Block { position, velocity, mass, other };

ToleranceSettings block_tol(double base, Block which, double value) {
  ToleranceSettings t;
  t.rtol = 0.0;
  t.atol_position_m = t.atol_velocity_mps = t.atol_mass_kg = t.atol_other = base;
  switch (which) {
    case Block::position: t.atol_position_m = value; break;
    case Block::velocity: t.atol_velocity_mps = value; break;
    case Block::mass: t.atol_mass_kg = value; break;
    case Block::other: t.atol_other = value; break;
  }
  return t;
}

struct BlockRun {
  std::int64_t steps;
  double err;
  Eigen::Matrix<double, 8, 1> x;
};

template <int D, class T>
BlockRun run_driven(const ToleranceSettings& tol) {
  OneDrivenBlock<D> sys;
  EmbeddedStepper<OneDrivenBlock<D>, T> st(tol);
  Eigen::Matrix<double, 8, 1> x0 = Eigen::Matrix<double, 8, 1>::Zero();
  for (int i = 0; i < 8; ++i) if (i != D) x0[i] = 1.0 + i;  // constant, non-zero (rtol = 0 anyway)
  PropagateOptions opt;
  opt.t_end = 10.0;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::ok) << r.message;
  return {r.counters.steps, std::abs(r.x[D] - sys.exact(opt.t_end)), r.x};
}

template <int D, class T>
void check_driven_block(Block driven, double min_step_ratio) {
  const double base = 1e-8, tight = 1e-12;
  const BlockRun ref = run_driven<D, T>(block_tol(base, driven, base));
  for (const Block b : {Block::position, Block::velocity, Block::mass, Block::other}) {
    const BlockRun run = run_driven<D, T>(block_tol(base, b, tight));
    std::printf("  %-8s driven component %d, atol of block %d → 1e-12: %lld steps (base %lld), "
                "err %.2e (base %.2e)\n",
                std::string(T::name).c_str(), D, static_cast<int>(b),
                static_cast<long long>(run.steps), static_cast<long long>(ref.steps), run.err,
                ref.err);
    if (b == driven) {
      // 1e4 tighter ⇒ steps × (1e4)^{1/(q+1)} (6.3 for RKF4(5), 3.2 for 8(7)), error much smaller
      EXPECT_GT(static_cast<double>(run.steps), min_step_ratio * static_cast<double>(ref.steps))
          << T::name << " block " << static_cast<int>(b);
      EXPECT_LT(run.err, 0.01 * ref.err) << T::name << " block " << static_cast<int>(b);
    } else {
      EXPECT_EQ(run.steps, ref.steps) << T::name << " block " << static_cast<int>(b);
      EXPECT_EQ(run.x, ref.x) << T::name << " block " << static_cast<int>(b);
    }
  }
  // The driven block's atol sets its accuracy: error within the accumulated local tolerances.
  EXPECT_LT(ref.err, base * static_cast<double>(ref.steps)) << T::name;
}

TEST(Adaptive, PerBlockAtolOnlyTheDrivenBlockCounts) {
  check_driven_block<1, RKF45>(Block::position, 4.0);
  check_driven_block<4, RKF45>(Block::velocity, 4.0);
  check_driven_block<6, RKF45>(Block::mass, 4.0);
  check_driven_block<7, RKF45>(Block::other, 4.0);
  check_driven_block<1, DOPRI87>(Block::position, 2.0);
  check_driven_block<4, DOPRI87>(Block::velocity, 2.0);
  check_driven_block<6, DOPRI87>(Block::mass, 2.0);
  check_driven_block<7, DOPRI87>(Block::other, 2.0);
}

// ---------------------------------------------------------------------------------------------
// Step-size controller pinned to its formula. On the quadrature x' = t⁴ (x = t⁵/5), RKF4(5)'s
// error estimate is known in closed form: e = h Σ_j (b_j − bhat_j) f(t + c_j h), and since both
// weight sets integrate polynomials of degree ≤ 3 exactly, only the t⁴ term of (t + c_j h)⁴
// survives:  e = h⁵ Σ_j (b_j − bhat_j) c_j⁴ = h⁵/2080 — for every t, not just t = 0.
// Fehlberg's coefficients (NASA TR R-316, 1969) are written out here, independent of tableaus.hpp.
// With rtol = 0, r = |e|/atol = (h/h_opt)⁵, h_opt = (2080·atol)^{1/5}, so the elementary
// controller h_new = h·clamp(safety·r^{−1/5}, min_shrink, max_growth) proposes exactly
// safety·h_opt after any accepted step whose factor is not clamped.
struct Quartic {
  static constexpr int N = 1;
  static constexpr int max_switches = 0;
  static constexpr std::array<ode::StateKind, N> state_kinds{ode::StateKind::other};
  using Mode = testsys::NoMode;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S& t, const S*, S* dx, const Mode&) const {
    dx[0] = (t * t) * (t * t);
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};
using Vec1 = Eigen::Matrix<double, 1, 1>;

// Σ_j (b5_j − b4_j) c_j⁴ of Fehlberg 4(5), from the published rationals (= 1/2080).
double fehlberg45_quartic_error_constant() {
  const double c[6] = {0.0, 1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0};
  const double b5[6] = {16.0 / 135.0, 0.0, 6656.0 / 12825.0, 28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0};
  const double b4[6] = {25.0 / 216.0, 0.0, 1408.0 / 2565.0, 2197.0 / 4104.0, -1.0 / 5.0, 0.0};
  double s = 0.0;
  for (int j = 0; j < 6; ++j) s += (b5[j] - b4[j]) * std::pow(c[j], 4);
  return std::abs(s);
}

constexpr double kQuarticAtol = 1e-7;
double quartic_h_opt() { return std::pow(kQuarticAtol / fehlberg45_quartic_error_constant(), 0.2); }

ToleranceSettings quartic_tol() {
  ToleranceSettings t;
  t.rtol = 0.0;
  t.atol_position_m = t.atol_velocity_mps = t.atol_mass_kg = t.atol_other = kQuarticAtol;
  return t;
}

// RKF4(5) on x' = t⁴ from (0, 0) under `ctl`, reset with the initial step h0 (≤ 0: the
// control's own); step() takes one step with h_max = ∞ and advances (t, x) when it is accepted.
struct QuarticRun {
  EmbeddedStepper<Quartic, RKF45> st;
  Vec1 x = Vec1::Zero();
  double t = 0.0, h = 0.0;
  QuarticRun(const StepControl& ctl, double h0) : st(quartic_tol(), ctl) { st.reset(0.0, x, h0); }
  StepStatus step() {
    Vec1 xn;
    const StepStatus s = st.step(Quartic{}, {}, t, x, ode::never, h, xn);
    if (s == StepStatus::ok) {
      t += h;
      x = xn;
    }
    return s;
  }
};

TEST(AdaptiveControl, ErrorConstantFromTheLiterature) {
  EXPECT_NEAR(fehlberg45_quartic_error_constant(), 1.0 / 2080.0, 1e-16);  // cancellation: 2e-14 rel.
  // h_opt ≈ 0.348 s for atol 1e-7; the controller's behaviour below is in units of it.
  EXPECT_NEAR(quartic_h_opt(), std::pow(2080e-7, 0.2), 1e-15);
}

// Safety factor and exponent 1/(q+1) = 1/5: from h0 = h_opt/2 (r = 1/32, accepted) the proposal
// is h0·safety·32^{1/5} = safety·h_opt; from there on it stays at safety·h_opt.
// Catches: the safety factor not applied or taken from elsewhere (0.7 must give 0.7·h_opt), an
// exponent 1/q or 1/(q+2) (proposal 0.9·h_opt·2^{±1/20…} ≠ 0.9·h_opt), a wrong error norm.
TEST(AdaptiveControl, SafetyFactorAndExponentGiveTheFormulaStep) {
  const double h_opt = quartic_h_opt();
  for (const double safety : {0.9, 0.7}) {
    StepControl ctl;
    ctl.safety = safety;
    const double h0 = 0.5 * h_opt;
    QuarticRun run(ctl, h0);
    ASSERT_EQ(run.step(), StepStatus::ok);
    EXPECT_EQ(run.h, h0);
    const double r0 = fehlberg45_quartic_error_constant() * std::pow(h0, 5) / kQuarticAtol;
    EXPECT_NEAR(r0, 1.0 / 32.0, 1e-14);
    const double expected = h0 * safety * std::pow(r0, -0.2);
    EXPECT_NEAR(run.st.suggested_step(), expected, 1e-12 * expected) << "safety " << safety;
    EXPECT_NEAR(run.st.suggested_step(), safety * h_opt, 1e-12 * h_opt);
    for (int i = 0; i < 5; ++i) {  // the fixed point of the controller (t ≤ 2: the estimate's
                                   // cancellation of the (t + c_j h)⁴ terms costs ≤ ~1e-10)
      ASSERT_EQ(run.step(), StepStatus::ok);
      EXPECT_NEAR(run.h, safety * h_opt, 1e-9 * h_opt);
      EXPECT_NEAR(run.st.suggested_step(), safety * h_opt, 1e-9 * h_opt);
    }
    EXPECT_EQ(run.st.counters().rejected_steps, 0);
    EXPECT_NEAR(run.x[0], std::pow(run.t, 5) / 5.0, 1e-9);  // the 5th-order solution is exact for t⁴
  }
}

// Growth limit: from h0 = 1e-4·h_opt the formula asks for ×9000, so every accepted step is exactly
// max_growth × the previous one until the formula's own value safety·h_opt is reached; no step
// ever grows by more. max_growth = 3 (non-default): a controller using the default 5, or none,
// fails the equality.
TEST(AdaptiveControl, GrowthLimitBetweenAcceptedSteps) {
  const double h_opt = quartic_h_opt();
  for (const double growth : {3.0, 5.0}) {
    StepControl ctl;
    ctl.max_growth = growth;
    double h_prev = 0.0;
    double h_expected = 1e-4 * h_opt;
    QuarticRun run(ctl, h_expected);
    const double& h = run.h;
    int clamped = 0;
    for (int i = 0; i < 14; ++i) {
      ASSERT_EQ(run.step(), StepStatus::ok);
      EXPECT_NEAR(h, h_expected, 1e-9 * h_expected) << "step " << i << ", max_growth " << growth;
      if (i > 0) {
        EXPECT_LE(h / h_prev, growth * (1.0 + 1e-12)) << "step " << i;
      }
      // next: h·min(safety·r^{−1/5}, max_growth) = min(0.9·h_opt, max_growth·h)
      const double formula = 0.9 * h_opt;
      if (growth * h < formula) ++clamped;
      h_expected = std::min(formula, growth * h);
      h_prev = h;
    }
    EXPECT_GE(clamped, 5);  // the limit did bind (ln 9000/ln 5 ≈ 5.7 clamped steps at least)
    EXPECT_EQ(run.st.counters().rejected_steps, 0);
  }
}

// Rejections. First trial after reset(): factor clamped to [0.01, 1] (documented in
// steppers.hpp); later trials of the same step: to [min_shrink, 1].
// (a) h0 = 3·h_opt: r = 243 > 1, h = h0·0.9·243^{−1/5} = 0.9·h_opt, accepted (one rejection).
// (b) h0 = 1000·h_opt, min_shrink = 0.095: 0.9·r^{−1/5} = 9e-4 → clamped to 0.01 → h = 10·h_opt;
//     r = 1e5 → 0.09 → clamped to min_shrink → h = 0.95·h_opt, r = 0.774 accepted (2 rejections).
//     Without the min_shrink clamp (or with the first trial's [0.01, 1] limits also on the
//     second) the step would be 0.9·h_opt; with min_shrink already on the first trial the second
//     trial would be 95·h_opt (rejected again, 3 rejections).
TEST(AdaptiveControl, RejectionShrinkFollowsTheFormulaAndItsLimits) {
  const double h_opt = quartic_h_opt();
  // From h0, the first accepted step must be h_expected after `rejections` rejections, with no
  // growth right after a rejection (the proposal is ≤ the step taken).
  auto expect_first_step = [&](const StepControl& ctl, double h0, double h_expected, long long rejections) {
    QuarticRun run(ctl, h0);
    ASSERT_EQ(run.step(), StepStatus::ok);
    EXPECT_NEAR(run.h, h_expected, 1e-12 * h_opt);
    EXPECT_EQ(run.st.counters().rejected_steps, rejections);
    EXPECT_LE(run.st.suggested_step(), run.h * (1.0 + 1e-12));
  };
  expect_first_step(StepControl{}, 3.0 * h_opt, 0.9 * h_opt, 1);  // (a)
  StepControl ctl;
  ctl.min_shrink = 0.095;
  expect_first_step(ctl, 1000.0 * h_opt, 0.95 * h_opt, 2);  // (b)
}

// max_step_s caps every step (and the initial one): with max_step_s = 0.3·h_opt below the
// controller's 0.9·h_opt every accepted step is exactly the cap; with 2·h_opt it never binds.
TEST(AdaptiveControl, MaxStepCapsEveryAcceptedStep) {
  const double h_opt = quartic_h_opt();
  for (const double cap : {0.3 * h_opt, 2.0 * h_opt}) {
    StepControl ctl;
    ctl.max_step_s = cap;
    ctl.initial_step_s = 10.0 * h_opt;  // clamped to the cap (then rejected if the cap is 2·h_opt)
    QuarticRun run(ctl, 0.0);
    for (int i = 0; i < 10; ++i) {
      ASSERT_EQ(run.step(), StepStatus::ok);
      EXPECT_LE(run.h, cap) << "step " << i;
      // (t up to 1.7: the estimate's cancellation of (t + c_j h)⁴ terms costs ~1e-10 relative)
      EXPECT_NEAR(run.h, std::min(cap, 0.9 * h_opt), 1e-9 * h_opt) << "step " << i;
    }
  }
}

// min_step_s: from h0 = 2·h_opt the first rejection asks for 0.9·h_opt. With min_step_s = h_opt
// that is below the minimum → step_underflow (no state advance); with 0.8·h_opt it is allowed.
// Through the driver the status is PropagationStatus::step_underflow.
TEST(AdaptiveControl, StepBelowMinStepIsUnderflow) {
  const double h_opt = quartic_h_opt();
  for (const double min_step : {0.8 * h_opt, 1.0 * h_opt}) {
    StepControl ctl;
    ctl.min_step_s = min_step;
    QuarticRun run(ctl, 2.0 * h_opt);
    const StepStatus s = run.step();
    if (min_step < 0.9 * h_opt) {
      EXPECT_EQ(s, StepStatus::ok);
      EXPECT_NEAR(run.h, 0.9 * h_opt, 1e-12 * h_opt);
    } else {
      EXPECT_EQ(s, StepStatus::step_underflow);
      EXPECT_EQ(run.h, 0.0);
      EXPECT_EQ(run.t, 0.0);
    }
  }
  StepControl ctl;
  ctl.min_step_s = 1.0 * h_opt;
  ctl.initial_step_s = 2.0 * h_opt;
  EmbeddedStepper<Quartic, RKF45> st(quartic_tol(), ctl);
  PropagateOptions opt;
  opt.t_end = 10.0;
  const auto r = propagate(Quartic{}, st, 0.0, Vec1::Zero(), opt);
  EXPECT_EQ(r.status, PropagationStatus::step_underflow) << r.message;
  EXPECT_FALSE(r.success());
}

// Exponent of the 8(7) pair: on x' = t⁷ DOPRI8(7)'s estimate is C·h⁸ (the 8th-order weights
// integrate t⁷ exactly, the 7th-order ones every degree ≤ 6, so only the h⁸ term survives; C is
// not needed). With the exponent 1/8 (erratum VB-14 of docs/model.md §12) the proposal
// h0·safety·(atol/(C h0⁸))^{1/8} = safety·(atol/C)^{1/8} does not depend on h0: two accepted
// first steps of different size must propose the same next step. An exponent 1/9 (1/(order+1))
// would make them differ by 2^{1/9} (8 %), 1/7 by 2^{−1/7}.
struct Septic : Quartic {
  template <class S>
  void rhs(const S& t, const S*, S* dx, const Mode&) const {
    const S t2 = t * t;
    dx[0] = t2 * t2 * t2 * t;
  }
};

TEST(AdaptiveControl, DOPRI87ExponentIsOneEighth) {
  std::array<double, 2> proposal{};
  const std::array<double, 2> h0{1e-2, 2e-2};
  for (std::size_t k = 0; k < 2; ++k) {
    StepControl ctl;
    ctl.max_growth = 1e12;  // the formula alone
    ToleranceSettings tol = quartic_tol();
    tol.atol_other = 1e-3;
    EmbeddedStepper<Septic, DOPRI87> st(tol, ctl);
    Vec1 x = Vec1::Zero(), xn;
    st.reset(0.0, x, h0[k]);
    double h = 0.0;
    ASSERT_EQ(st.step(Septic{}, {}, 0.0, x, ode::never, h, xn), StepStatus::ok);
    ASSERT_EQ(h, h0[k]);
    ASSERT_EQ(st.counters().rejected_steps, 0);
    proposal[k] = st.suggested_step();
  }
  std::printf("  DOPRI87 on t^7: proposals %.15g, %.15g\n", proposal[0], proposal[1]);
  EXPECT_GT(proposal[0], 10.0 * h0[1]);  // a real estimate (≠ 0 would give max_growth·h0)
  EXPECT_LT(proposal[0], 1e6);
  EXPECT_NEAR(proposal[1], proposal[0], 1e-9 * proposal[0]);
}

}  // namespace
}  // namespace trajopt::integrators::rk
