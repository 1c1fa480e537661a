#pragma once
// Small HybridSystems for the TSI tests, written once as templates over the scalar type with
// trajopt::sm:: math, exactly as the real models are (so they exercise the Var tracing path).
#include <array>
#include <cmath>

#include "core/scalar.hpp"
#include "core/vec3.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::taylor::testing {

struct NoMode {
  int id = 0;
};

// Boilerplate of a single-mode system without events.
template <class Derived>
struct SmoothSystem {
  using Mode = NoMode;
  static constexpr int max_switches = 0;
  Mode initial_mode(double, const double*) const { return {}; }
  int num_switches(const Mode&) const { return 0; }
  template <class S> void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// x' = −λ x, exact x0 e^{−λ t}; one switching function g = x − level (to test its polynomial).
struct Decay {
  static constexpr int N = 1;
  static constexpr int max_switches = 1;
  static constexpr std::array<ode::StateKind, 1> state_kinds{ode::StateKind::other};
  using Mode = NoMode;
  double lambda = 0.7;
  double level = 0.5;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const { dx[0] = -lambda * x[0]; }
  int num_switches(const Mode&) const { return 1; }
  template <class S> void switching(const S&, const S* x, const Mode&, S* g) const { g[0] = x[0] - level; }
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
};

// x'' = −ω² x as (x, v); exact x = cos ωt, v = −ω sin ωt from (1, 0).
struct Oscillator : SmoothSystem<Oscillator> {
  static constexpr int N = 2;
  static constexpr std::array<ode::StateKind, 2> state_kinds{ode::StateKind::position, ode::StateKind::velocity};
  double omega = 2.0;
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[1];
    dx[1] = -(omega * omega) * x[0];
  }
};

// x' = 2t cos(t²), exact x = sin(t²) from x(0) = 0. Its series about t = 0 has non-zero
// coefficients only at orders 2, 6, 10, … (≡ 2 mod 4): at an order K ≡ 0 or 1 (mod 4), e.g.
// K = 12, the last two coefficients X(K−1), X(K) are exact zeros and the a-priori step-size rule
// sees no limit at all there — the case an a-posteriori check exists for.
struct SineOfSquare : SmoothSystem<SineOfSquare> {
  static constexpr int N = 1;
  static constexpr std::array<ode::StateKind, 1> state_kinds{ode::StateKind::other};
  template <class S> void rhs(const S& t, const S*, S* dx, const Mode&) const { dx[0] = 2.0 * t * sm::cos(t * t); }
};

// Two-body problem in Cartesian coordinates, r'' = −μ r/|r|³, written with Vec3<S> and
// sm::pow so that the same template is the double RHS and the traced tape.
struct Kepler : SmoothSystem<Kepler> {
  static constexpr int N = 6;
  static constexpr std::array<ode::StateKind, 6> state_kinds{
      ode::StateKind::position, ode::StateKind::position, ode::StateKind::position,
      ode::StateKind::velocity, ode::StateKind::velocity, ode::StateKind::velocity};
  double mu = 1.0;
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const {
    const Vec3<S> r{x[0], x[1], x[2]};
    const S r2 = squared_norm(r);
    const S k = -mu * sm::pow(r2, -1.5);
    dx[0] = x[3];
    dx[1] = x[4];
    dx[2] = x[5];
    dx[3] = k * r.x;
    dx[4] = k * r.y;
    dx[5] = k * r.z;
  }
};

// The same two-body problem written with sm::sqrt: 1/(r·r²), a second tape route.
struct KeplerSqrt : SmoothSystem<KeplerSqrt> {
  static constexpr int N = 6;
  static constexpr std::array<ode::StateKind, 6> state_kinds = Kepler::state_kinds;
  double mu = 1.0;
  template <class S> void rhs(const S&, const S* x, S* dx, const Mode&) const {
    const Vec3<S> r{x[0], x[1], x[2]};
    const S rn = norm(r);
    const Vec3<S> a = (-mu / (rn * squared_norm(r))) * r;
    dx[0] = x[3];
    dx[1] = x[4];
    dx[2] = x[5];
    dx[3] = a.x;
    dx[4] = a.y;
    dx[5] = a.z;
  }
};

// Analytic Kepler orbit (elements a, e, i, Ω, ω, M0; μ), evaluated in long double.
struct KeplerOrbit {
  long double mu = 1, a = 1, e = 0.2, inc = 0.5, raan = 0.3, argp = 1.1, m0 = 0.4;
  long double period() const { return 2 * 3.14159265358979323846264338327950288L * std::sqrt(a * a * a / mu); }
  std::array<long double, 6> state(long double t) const {
    const long double n = std::sqrt(mu / (a * a * a));
    const long double M = m0 + n * t;
    long double E = M;
    for (int it = 0; it < 60; ++it) E -= (E - e * std::sin(E) - M) / (1 - e * std::cos(E));
    const long double b = a * std::sqrt(1 - e * e);
    const long double px = a * (std::cos(E) - e), py = b * std::sin(E);
    const long double edot = n / (1 - e * std::cos(E));
    const long double vx = -a * std::sin(E) * edot, vy = b * std::cos(E) * edot;
    // perifocal → inertial: R3(−Ω) R1(−i) R3(−ω)
    const long double cO = std::cos(raan), sO = std::sin(raan), ci = std::cos(inc), si = std::sin(inc),
                      cw = std::cos(argp), sw = std::sin(argp);
    const long double P[3] = {cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si};
    const long double Q[3] = {-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si};
    return {px * P[0] + py * Q[0], px * P[1] + py * Q[1], px * P[2] + py * Q[2],
            vx * P[0] + vy * Q[0], vx * P[1] + vy * Q[1], vx * P[2] + vy * Q[2]};
  }
  long double energy() const { return -mu / (2 * a); }
};

}  // namespace trajopt::taylor::testing
