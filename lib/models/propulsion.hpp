#pragma once
// Propulsion (docs/model.md §6): stages with constant thrust/Isp or a thrust table (time since
// ignition → thrust [, Isp], linear interpolation), ṁ = −T/(g0 Isp), a burn schedule (any
// number of burns per stage: restartable stage 2), instantaneous separation of a stage's inert
// mass, coasts between burns, and the rocket equation for the impulsive insertion burn.
//
// A table's knots (ignition + t_k) are time events; the active table interval is part of the
// ODE's Mode, so the thrust inside an interval is a linear function of t, traced smoothly.
// Outside [t_0, t_last] of its table a stage gives no thrust.
//
// Vacuum form (nozzle_exit_area_m2 > 0, docs/model.md §6): thrust_n and isp_s are the vacuum
// values, the mass flow T_vac/(g0 Isp_vac) is fixed, and the delivered thrust is
// T_vac − p(h)·A_e (the back-pressure on the exit plane), so the effective Isp drops with the
// ambient pressure. Not combined with a thrust table (validate_stage refuses it).
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/constants.hpp"

namespace trajopt::models {

struct ThrustTable {
  std::vector<double> time_s;    // since ignition, strictly increasing, ≥ 2 rows
  std::vector<double> thrust_n;  // ≥ 0
  std::vector<double> isp_s;     // optional: empty → the stage's constant isp_s
};

struct Stage {
  std::string name;
  double thrust_n = 0;       // constant thrust (ignored when `table` has rows)
  double isp_s = 0;          // constant Isp (used when the table has no Isp column)
  double inert_mass_kg = 0;  // dropped at this stage's separation
  ThrustTable table;         // empty → constant thrust
  // Loaded propellant: a burn of this stage ends (burnout) when it is used up, never going
  // below the dry mass. Absent: the burns run as scheduled (the propellant follows from them).
  std::optional<double> propellant_kg;
  // Drag reference area while this is the lowest stage still attached; absent: the vehicle's.
  std::optional<double> reference_area_m2;
  // Nozzle exit area A_e [m²]: > 0 makes thrust_n, isp_s vacuum values (see the header).
  double nozzle_exit_area_m2 = 0;
  bool has_table() const { return !table.time_s.empty(); }
};

struct Burn {
  int stage = 0;          // index into the stage list
  double start_s = 0;     // ignition time (time since lift-off)
  double duration_s = 0;  // burnout at start_s + duration_s
  double throttle = 1.0;  // fraction of the stage thrust, in (0, 1]; Isp unchanged, so ṁ scales too
};

struct Separation {
  int stage = 0;       // this stage's inert mass is dropped ...
  double time_s = 0;   // ... instantly at this time
};

// ṁ = T/(g0 Isp) [kg/s] (Petrovic-T eq. 6.2 with g0 = 9.80665).
template <class S>
S mass_flow(const S& thrust_n, const S& isp_s) {
  return thrust_n / (constants::g0 * isp_s);
}
// Thrust a constant-thrust engine delivers at ambient pressure p [N]: throttle × T − p·A_e (the
// vacuum form; A_e = 0: throttle × T).
inline double delivered_thrust_n(const Stage& s, double throttle, double pressure_pa) {
  return throttle * s.thrust_n - pressure_pa * s.nozzle_exit_area_m2;
}
// Tsiolkovsky: propellant Δm = m0 (1 − exp(−|ΔV|/(g0 Isp))) (Petrovic-LS eq. 6.15).
inline double propellant_for_delta_v(double initial_mass_kg, double delta_v_mps, double isp_s) {
  return initial_mass_kg * (1.0 - std::exp(-std::abs(delta_v_mps) / (constants::g0 * isp_s)));
}
// ΔV = g0 Isp ln(m0/m1).
inline double delta_v_from_masses(double m0, double m1, double isp_s) { return constants::g0 * isp_s * std::log(m0 / m1); }

inline void validate_stage(const Stage& s) {
  if (!(s.inert_mass_kg >= 0)) throw std::invalid_argument("stage '" + s.name + "': inert mass must be ≥ 0");
  if (s.propellant_kg && !(*s.propellant_kg >= 0))
    throw std::invalid_argument("stage '" + s.name + "': propellant must be ≥ 0");
  if (!(s.nozzle_exit_area_m2 >= 0)) throw std::invalid_argument("stage '" + s.name + "': nozzle exit area must be ≥ 0");
  if (s.nozzle_exit_area_m2 > 0 && s.has_table())
    throw std::invalid_argument("stage '" + s.name + "': a thrust table cannot be combined with a nozzle exit area");
  if (!s.has_table()) {
    if (!(s.thrust_n >= 0)) throw std::invalid_argument("stage '" + s.name + "': thrust must be ≥ 0");
    if (!(s.isp_s > 0)) throw std::invalid_argument("stage '" + s.name + "': Isp must be > 0");
    return;
  }
  const auto& t = s.table;
  const std::size_t n = t.time_s.size();
  if (n < 2 || t.thrust_n.size() != n || (!t.isp_s.empty() && t.isp_s.size() != n))
    throw std::invalid_argument("stage '" + s.name + "': thrust table needs ≥ 2 rows and matching columns");
  if (t.isp_s.empty() && !(s.isp_s > 0)) throw std::invalid_argument("stage '" + s.name + "': Isp must be > 0");
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && !(t.time_s[i] > t.time_s[i - 1]))
      throw std::invalid_argument("stage '" + s.name + "': thrust table time must increase strictly");
    if (!(t.thrust_n[i] >= 0)) throw std::invalid_argument("stage '" + s.name + "': table thrust must be ≥ 0");
    if (!t.isp_s.empty() && !(t.isp_s[i] > 0)) throw std::invalid_argument("stage '" + s.name + "': table Isp must be > 0");
  }
}

// Table interval for time since ignition tau: k with t_k ≤ tau < t_{k+1}; −1 outside the table.
inline int thrust_interval_at(const Stage& s, double tau) {
  if (!s.has_table()) return 0;
  const auto& t = s.table.time_s;
  if (tau < t.front() || tau >= t.back()) return -1;
  int k = 0;
  while (tau >= t[k + 1]) ++k;
  return k;
}

// Thrust [N] and Isp [s] at time since ignition tau in table interval k (see thrust_interval_at).
template <class S>
S stage_thrust(const Stage& s, const S& tau, int k) {
  if (!s.has_table()) return S(s.thrust_n);
  if (k < 0) return S(0.0);
  const auto& t = s.table;
  const double slope = (t.thrust_n[k + 1] - t.thrust_n[k]) / (t.time_s[k + 1] - t.time_s[k]);
  return t.thrust_n[k] + slope * (tau - t.time_s[k]);
}
template <class S>
S stage_isp(const Stage& s, const S& tau, int k) {
  if (!s.has_table() || s.table.isp_s.empty()) return S(s.isp_s);
  const auto& t = s.table;
  if (k < 0) return S(t.isp_s.back());  // no thrust there; any positive Isp keeps ṁ = 0 finite
  const double slope = (t.isp_s[k + 1] - t.isp_s[k]) / (t.time_s[k + 1] - t.time_s[k]);
  return t.isp_s[k] + slope * (tau - t.time_s[k]);
}

}  // namespace trajopt::models
