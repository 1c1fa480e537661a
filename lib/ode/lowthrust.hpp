#pragma once
// Low-thrust propagation about a point-mass central body (docs/model.md §10.3, the GTOC3-like
// model of VandenBroeck): gravity −μ r/r³ plus a thrust given in the velocity frame (models/
// lowthrust_thrust.hpp), ṁ = −|F|/(g0 Isp). Two state representations, both HybridSystems:
//   * LowThrustCartesianSystem, N = 7: r, v, m (VandenBroeck eq. 6.2, errata VB-1 and VB-15 avoided);
//   * LowThrustUsmSystem, N = 8: USM7 (C, R_f1, R_f2, ε1, ε2, ε3, η) + m, with the equations of
//     variation (3.8a–g) and the perturbing acceleration in RTN from the VF by (3.16):
//       f_e1 = f_x sinγ − f_y cosγ,  f_e2 = f_x cosγ + f_y sinγ,  f_e3 = f_z,
//     sinγ = v_e1/v, cosγ = v_e2/v (no trig; NOT the Z(γ) of eqs. 2.25–2.27, erratum VB-3).
// The right-hand sides use only sm:: functions and Vec3 and never branch on scalar values
// (branches are on the configuration only), so the automatic Taylor engine traces them whole:
// no truncation of the thrust derivatives (the thesis's eq. 5.29, erratum VB-10/11 of docs/model.md §12).
// Mode = the thrust-table segment; the knots and the end time are time events, so no step of
// any integrator straddles a knot.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/usm.hpp"
#include "core/vec3.hpp"
#include "models/lowthrust_thrust.hpp"
#include "ode/diverged.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::ode {

struct LowThrustConfig {
  double mu = 1.32712440018e20;  // central body [m³/s²] (the Sun, GTOC3 value; docs/model.md §10.3)
  double body_radius_m = 6.957e8; // reference sphere for the altitude output only (IAU nominal R_sun)
  bool gravity = true;            // false: thrust only (VandenBroeck Table 6.1 test)
  double initial_mass_kg = 2000.0;
  double isp_s = 3000.0;
  bool constant_mass = false;     // ṁ = 0 (VandenBroeck Table 6.1 assumes a constant 2000 kg)
  models::VfThrust thrust;
  // Initial state: Kepler elements (use_elements) or a Cartesian state.
  bool use_elements = true;
  elements::KeplerElements initial_elements;
  elements::CartesianState initial_cartesian;
  double end_time_s = 315576000.0;  // 10 Julian years
};

struct LowThrustMode {
  int segment = 0;  // thrust-table segment (models::NaturalCubicSpline::piece)
  bool operator==(const LowThrustMode&) const = default;
};

namespace detail {

// The time-event logic and thrust bookkeeping shared by both representations.
class LowThrustBase {
 public:
  using Mode = LowThrustMode;
  static constexpr int max_switches = 0;

  explicit LowThrustBase(LowThrustConfig c) : cfg_(std::move(c)), tangential_only_(cfg_.thrust.tangential_only()) {}
  const LowThrustConfig& config() const { return cfg_; }

  Mode initial_mode(double t, const double*) const { return {cfg_.thrust.segment_of(t)}; }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double t, const Mode& m) const {
    const double k = cfg_.thrust.next_knot(m.segment);
    const double e = t < cfg_.end_time_s ? cfg_.end_time_s : never;
    return (k > t && k < e) ? k : e;
  }
  EventAction on_time_event(double t, double*, Mode& m) const {
    if (t >= cfg_.end_time_s) {
      m.segment = std::max(m.segment, cfg_.thrust.segment_of(t));
      return {true, true, "end", "end time"};
    }
    m.segment = std::max(m.segment + 1, cfg_.thrust.segment_of(t));
    return {false, true, "thrust_knot", "segment " + std::to_string(m.segment)};
  }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {false, false, "", ""}; }

  // Thrust magnitude [N] at t in mode m (the trajectory.csv thrust_n column).
  double thrust_n(double t, const Mode& m) const { return cfg_.thrust.magnitude(t, m.segment); }

 protected:
  template <class S>
  S mass_rate(const S& t, const Mode& m) const {
    if (cfg_.constant_mass || !cfg_.thrust.thrusting()) return S(0.0);
    return cfg_.thrust.magnitude(t, m.segment) * (-1.0 / (constants::g0 * cfg_.isp_s));
  }

  LowThrustConfig cfg_;
  bool tangential_only_;
};

}  // namespace detail

class LowThrustCartesianSystem : public detail::LowThrustBase {
 public:
  static constexpr int N = 7;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::position, StateKind::position,
                                                        StateKind::velocity, StateKind::velocity, StateKind::velocity,
                                                        StateKind::mass};
  explicit LowThrustCartesianSystem(LowThrustConfig c = {}) : LowThrustBase(std::move(c)) {}

  std::array<double, N> initial_state() const {
    const auto s = cfg_.use_elements ? elements::cartesian_from_kepler(cfg_.initial_elements, cfg_.mu) : cfg_.initial_cartesian;
    return {s.r.x, s.r.y, s.r.z, s.v.x, s.v.y, s.v.z, cfg_.initial_mass_kg};
  }
  elements::CartesianState cartesian(const double* x) const { return {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}; }
  // Faster than light: diverged (ode/diverged.hpp).
  std::string diverged(double /*t*/, const double* x) const { return speed_beyond_light(x[3], x[4], x[5]); }

  template <class S>
  void rhs(const S& t, const S* x, S* dxdt, const Mode& m) const {
    const Vec3<S> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    Vec3<S> a{S(0.0), S(0.0), S(0.0)};
    if (cfg_.gravity) {
      const S r2 = squared_norm(r);
      const S k = (-cfg_.mu) / (r2 * sm::sqrt(r2));
      a = k * r;
    }
    if (cfg_.thrust.thrusting()) {
      // VF → inertial (seed eqs. 2.19–2.23 with errata 2): x̂ = v/|v|, ẑ = (r×v)/|r×v|, ŷ = ẑ×x̂,
      // written with as few divisions as possible (each one is a full recurrence in the tape):
      // a_T = F_x/(m|v|) v,  a_N = F_y/(m|v||h|) (h × v),  a_B = F_z/(m|h|) h.
      const Vec3<S> F = cfg_.thrust.force(t, m.segment);
      const S mv = x[6] * sm::sqrt(squared_norm(v));
      a = a + (F.x / mv) * v;
      if (!tangential_only_) {
        const Vec3<S> h = cross(r, v);
        const S mh = x[6] * sm::sqrt(squared_norm(h));
        a = a + (F.y / (mv * sm::sqrt(squared_norm(h)))) * cross(h, v) + (F.z / mh) * h;
      }
    }
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = a.x;
    dxdt[4] = a.y;
    dxdt[5] = a.z;
    dxdt[6] = mass_rate(t, m);
  }
};

class LowThrustUsmSystem : public detail::LowThrustBase {
 public:
  static constexpr int N = 8;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::velocity, StateKind::velocity, StateKind::velocity,
                                                        StateKind::other,    StateKind::other,    StateKind::other,
                                                        StateKind::other,    StateKind::mass};
  // Throws std::invalid_argument without gravity (USM7 needs μ > 0: C = μ/h).
  explicit LowThrustUsmSystem(LowThrustConfig c = {}) : LowThrustBase(std::move(c)) {
    if (!cfg_.gravity || !(cfg_.mu > 0)) throw std::invalid_argument("USM7 needs a central body (gravity on, mu > 0)");
  }

  // Throws usm::UsmSingularity for a pure retrograde initial orbit.
  std::array<double, N> initial_state() const {
    const usm::UsmElements u = cfg_.use_elements ? usm::usm_from_kepler(cfg_.initial_elements, cfg_.mu)
                                                 : usm::usm_from_cartesian(cfg_.initial_cartesian.r, cfg_.initial_cartesian.v, cfg_.mu);
    return {u.C, u.Rf1, u.Rf2, u.e1, u.e2, u.e3, u.eta, cfg_.initial_mass_kg};
  }
  static usm::UsmElements elements_of(const double* x) { return {x[0], x[1], x[2], x[3], x[4], x[5], x[6]}; }
  elements::CartesianState cartesian(const double* x) const { return usm::cartesian_from_usm(elements_of(x), cfg_.mu); }
  // Faster than light, without the conversion: |v − C ê2| = |R|, so |v| ≤ |C| + |R| (ode/diverged.hpp).
  std::string diverged(double /*t*/, const double* x) const {
    const double bound = std::abs(x[0]) + std::sqrt(x[1] * x[1] + x[2] * x[2]);
    return bound < constants::speed_of_light ? std::string() : speed_beyond_light(bound, 0.0, 0.0);
  }

  template <class S>
  void rhs(const S& t, const S* x, S* dxdt, const Mode& m) const {
    const S &C = x[0], &Rf1 = x[1], &Rf2 = x[2], &q1 = x[3], &q2 = x[4], &q3 = x[5], &q4 = x[6];
    const auto a = usm::usm_aux(C, Rf1, Rf2, q1, q2, q3, q4);
    const S w3 = C * a.ve2 * a.ve2 * (1.0 / cfg_.mu);  // (3.12)
    if (!cfg_.thrust.thrusting()) {
      for (int i = 0; i < 3; ++i) dxdt[i] = S(0.0);
      dxdt[3] = 0.5 * (w3 * q2);
      dxdt[4] = -0.5 * (w3 * q1);
      dxdt[5] = 0.5 * (w3 * q4);
      dxdt[6] = -0.5 * (w3 * q3);
      dxdt[7] = mass_rate(t, m);
      return;
    }
    const S inv_m = S(1.0) / x[7];
    const Vec3<S> f = cfg_.thrust.force(t, m.segment) * inv_m;  // VF acceleration
    const S inv_v = S(1.0) / sm::sqrt(a.ve1 * a.ve1 + a.ve2 * a.ve2);
    const S sg = a.ve1 * inv_v, cg = a.ve2 * inv_v;  // flight-path angle γ (5.30) without trig
    const S fx = f.x;
    const S inv_ve2 = S(1.0) / a.ve2;
    const S p = C * inv_ve2;  // (3.9)
    S fe1 = fx * sg, fe2 = fx * cg;
    if (tangential_only_) {
      dxdt[0] = -(p * fe2);
      dxdt[1] = fe1 * a.cos_lambda - fe2 * (1.0 + p) * a.sin_lambda;
      dxdt[2] = fe1 * a.sin_lambda + fe2 * (1.0 + p) * a.cos_lambda;
      dxdt[3] = 0.5 * (w3 * q2);
      dxdt[4] = -0.5 * (w3 * q1);
      dxdt[5] = 0.5 * (w3 * q4);
      dxdt[6] = -0.5 * (w3 * q3);
    } else {
      const S fy = f.y, fe3 = f.z;
      fe1 = fe1 - fy * cg;  // (3.16)
      fe2 = fe2 + fy * sg;
      const S w1 = fe3 * inv_ve2;  // (3.11)
      const S fl = w1 * a.l;       // f_e3 l / v_e2
      dxdt[0] = -(p * fe2);                                                        // (3.8a)
      dxdt[1] = fe1 * a.cos_lambda - fe2 * (1.0 + p) * a.sin_lambda - fl * Rf2;    // (3.8b)
      dxdt[2] = fe1 * a.sin_lambda + fe2 * (1.0 + p) * a.cos_lambda + fl * Rf1;    // (3.8c)
      dxdt[3] = 0.5 * (w3 * q2 + w1 * q4);                                         // (3.8d)
      dxdt[4] = 0.5 * (w1 * q3 - w3 * q1);                                         // (3.8e)
      dxdt[5] = 0.5 * (w3 * q4 - w1 * q2);                                         // (3.8f)
      dxdt[6] = -0.5 * (w1 * q1 + w3 * q3);                                        // (3.8g)
    }
    dxdt[7] = mass_rate(t, m);
  }
};

static_assert(HybridSystem<LowThrustCartesianSystem>);
static_assert(HybridSystem<LowThrustUsmSystem>);

}  // namespace trajopt::ode
