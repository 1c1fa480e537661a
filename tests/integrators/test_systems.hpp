#pragma once
// Small HybridSystems used only by the integrator tests, each with a known analytic solution.
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::testsys {

using ode::EventAction;
using ode::StateKind;

struct NoMode {
  int dummy = 0;
};

// x'' = −ω² x as (x, v). Exact: x = cos ωt, v = −ω sin ωt for x(0) = 1, v(0) = 0.
struct Oscillator {
  static constexpr int N = 2;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::velocity};
  using Mode = NoMode;
  double omega = 1.0;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[1];
    dx[1] = -(omega * omega) * x[0];
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// Oscillator x = cos t, v = −sin t with switches g0 = x (zero at π/2 + kπ) and g1 = v (zero at
// kπ), recorded only.
struct SwitchedOscillator : Oscillator {
  static constexpr int max_switches = 2;
  int num_switches(const Mode&) const { return 2; }
  template <class S>
  void switching(const S&, const S* x, const Mode&, S* g) const {
    g[0] = x[0];
    g[1] = x[1];
  }
  EventAction on_switch(int i, int, double, double*, Mode&) const {
    return {false, true, i == 0 ? "x_zero" : "v_zero", ""};
  }
};
static_assert(ode::HybridSystem<SwitchedOscillator>);

// Non-autonomous scalar ODE x' = −λ x + cos t (exercises the c_i of the stages):
//   x(t) = (x0 − λ/(1+λ²)) e^{−λt} + (λ cos t + sin t)/(1+λ²)
struct ForcedDecay {
  static constexpr int N = 1;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::other};
  using Mode = NoMode;
  double lambda = 0.7;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S& t, const S* x, S* dx, const Mode&) const {
    using std::cos;
    dx[0] = -lambda * x[0] + cos(t);
  }
  double exact(double t, double x0) const {
    const double d = 1.0 + lambda * lambda;
    return (x0 - lambda / d) * std::exp(-lambda * t) + (lambda * std::cos(t) + std::sin(t)) / d;
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// Two-body problem (r, v) in 3-D, μ in m³/s².
struct Kepler {
  static constexpr int N = 6;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{
      StateKind::position, StateKind::position, StateKind::position,
      StateKind::velocity, StateKind::velocity, StateKind::velocity};
  using Mode = NoMode;
  double mu = 4.2828314e13;  // Mars (docs/model.md §3)
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    using std::sqrt;
    const S r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const S r = sqrt(r2);
    const S k = -mu / (r2 * r);
    dx[0] = x[3];
    dx[1] = x[4];
    dx[2] = x[5];
    dx[3] = k * x[0];
    dx[4] = k * x[1];
    dx[5] = k * x[2];
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// Analytic Kepler orbit in the x-y plane with periapsis on +x: state at time t after
// periapsis, from Kepler's equation M = E − e sin E solved by Newton's method.
struct KeplerOrbit {
  double mu, a, e;
  double period() const { return 2.0 * std::numbers::pi * std::sqrt(a * a * a / mu); }
  std::array<double, 6> state(double t) const {
    const double n = std::sqrt(mu / (a * a * a));
    const double M = std::fmod(n * t, 2.0 * std::numbers::pi);
    double E = e < 0.8 ? M : std::numbers::pi;
    for (int k = 0; k < 50; ++k) {
      const double dE = (E - e * std::sin(E) - M) / (1.0 - e * std::cos(E));
      E -= dE;
      if (std::abs(dE) < 1e-16) break;
    }
    const double b = a * std::sqrt(1.0 - e * e);
    const double cE = std::cos(E), sE = std::sin(E);
    const double r = a * (1.0 - e * cE);
    const double Edot = n * a / r;
    return {a * (cE - e), b * sE, 0.0, -a * sE * Edot, b * cE * Edot, 0.0};
  }
};

// Ball falling under constant gravity, bouncing on y = 0 with restitution e:
// switch g0 = y; on a falling crossing v → −e v. Optionally terminates after n bounces.
struct BouncingBall {
  static constexpr int N = 2;
  static constexpr int max_switches = 1;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::velocity};
  struct Mode {
    int bounces = 0;
  };
  double g = 9.81;
  double restitution = 0.8;
  int terminate_after = 1000;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[1];
    dx[1] = S(-g);
  }
  int num_switches(const Mode&) const { return 1; }
  template <class S>
  void switching(const S&, const S* x, const Mode&, S* gv) const {
    gv[0] = x[0];
  }
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int direction, double, double* x, Mode& m) const {
    EventAction a;
    a.name = "bounce";
    if (direction < 0) {
      x[1] = -restitution * x[1];
      ++m.bounces;
    }
    a.terminate = m.bounces >= terminate_after;
    return a;
  }
  // Analytic bounce times from y0 > 0, v0 = 0: first impact t1 = sqrt(2 y0/g), then each
  // flight lasts 2 e^k v1 / g with v1 = g t1.
  double bounce_time(double y0, int k) const {  // k = 1, 2, ...
    const double t1 = std::sqrt(2.0 * y0 / g);
    double t = t1, v = g * t1;
    for (int i = 1; i < k; ++i) {
      v *= restitution;
      t += 2.0 * v / g;
    }
    return t;
  }
};

// x' = 1 (so x = t + const), with time events at t = 1, 2, 3, ...: each one adds `jump` to x
// and counts; switch g0 = x − level (crossing of a level, found as a state event).
struct TimeJump {
  static constexpr int N = 1;
  static constexpr int max_switches = 1;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::other};
  struct Mode {
    int jumps = 0;
  };
  double period = 1.0;
  double jump = 10.0;
  double level = 1e9;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S*, S* dx, const Mode&) const {
    dx[0] = S(1.0);
  }
  int num_switches(const Mode&) const { return 1; }
  template <class S>
  void switching(const S&, const S* x, const Mode&, S* gv) const {
    gv[0] = x[0] - level;
  }
  double next_time_event(double t, const Mode&) const {
    return (std::floor(t / period) + 1.0) * period;
  }
  EventAction on_time_event(double, double* x, Mode& m) const {
    x[0] += jump;
    ++m.jumps;
    return {false, true, "jump", ""};
  }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {false, true, "level", ""}; }
};

// Right-hand side that turns NaN once x[0] exceeds a threshold (a model leaving its domain).
struct NanAfter {
  static constexpr int N = 1;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::other};
  using Mode = NoMode;
  double threshold = 1.0;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[0] > threshold ? std::numeric_limits<double>::quiet_NaN() : 1.0;
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// x' = 1/(t* − t)² blows up at t* (finite-time singularity): the controller must shrink the
// step without bound → step_underflow.
struct BlowUp {
  static constexpr int N = 1;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::other};
  using Mode = NoMode;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[0] * x[0];  // x = 1/(1 − t) for x(0) = 1
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  EventAction on_time_event(double, double*, Mode&) const { return {}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

static_assert(ode::HybridSystem<Oscillator>);
static_assert(ode::HybridSystem<ForcedDecay>);
static_assert(ode::HybridSystem<Kepler>);
static_assert(ode::HybridSystem<BouncingBall>);
static_assert(ode::HybridSystem<TimeJump>);
static_assert(ode::HybridSystem<NanAfter>);
static_assert(ode::HybridSystem<BlowUp>);

}  // namespace trajopt::integrators::testsys
