#pragma once
// The MAV ascent ODE (docs/model.md §2–§8) as a trajopt::ode::HybridSystem.
//
// State (frame I, Mars-centred inertial, coincides with Mars-fixed at t = 0):
//   x = (r_x, r_y, r_z, v_x, v_y, v_z, m)  [m, m/s, kg]
//   ṙ = v,  v̇ = a_gravity + a_drag + a_thrust,  ṁ = −T/(g0 Isp)
//
// Everything piecewise is selected by the Mode, never by a branch on a traced value:
//   * guidance phase, active burn (stage), thrust-table interval, angle-programme segments,
//     drag on/off                         → changed at time events;
//   * atmosphere section (temperature sections, above-320-km continuation), C_D(M) segment,
//     impact, apoapsis in the final coast → changed at zero crossings of switching functions.
// After an altitude-section event the Mach number is re-evaluated with the new section's
// temperature before the C_D segment is re-selected (T jumps at the fit boundaries, docs/model.md §4.1).
//
// Switching functions, in this order, present only where meaningful for the mode:
//   altitude lower / upper section boundary  g = (h − b)/1000 m
//   Mach lower / upper C_D knot              g = V_G²/a² − M_k²  (no square root: smooth on the pad)
//   impact                                   g = (h − h_pad + margin)/1000 m
//   apoapsis (final coast only)              g = r·v / R   (radial velocity × |r|/R)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "core/dual.hpp"
#include "core/elements.hpp"
#include "core/frames.hpp"
#include "core/vec3.hpp"
#include "models/aerodynamics.hpp"
#include "models/atmosphere.hpp"
#include "models/gravity.hpp"
#include "models/guidance.hpp"
#include "models/propulsion.hpp"
#include "ode/ascent_config.hpp"
#include "ode/ascent_outcome.hpp"
#include "ode/ascent_propellant.hpp"
#include "ode/diverged.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::ode {

struct AscentMode {
  int phase = 0;               // index into AscentConfig::phases
  int burn = -1;               // index into AscentConfig::burns, −1 when coasting
  int stage = -1;              // burning stage, −1 when coasting
  int thrust_interval = 0;     // thrust-table interval (−1: outside the table, no thrust)
  int elevation_segment = 0;   // AngleProgram segments of the current phase
  int azimuth_segment = 0;
  int atmosphere_section = 0;  // Atmosphere section (mars fit: 0–4 temperature, 5 above 320 km)
  int cd_segment = 0;          // DragCoefficient segment
  bool drag_on = true;
  bool coast_to_apoapsis = false;  // after the last burnout, with apoapsis stop or insertion
  int stack = 0;                   // lowest stage still attached (its drag reference area)
  unsigned groups = 0;             // bit g: element group g burning
  std::array<int, 8> group_interval{};  // thrust-table interval of each burning group
  int next_event = 0;              // index of the next unprocessed time event (time_events())
};

// What AscentSystem::rhs reads from the current guidance phase of the configuration, as
// scalars of type S: its own thrust [N] (used only where the phase sets one) and its constant
// elevation and azimuth [rad]. Used only where the phase's angle programmes are constant.
template <class S>
struct AscentPhaseValues {
  S thrust_n{}, elevation_rad{}, azimuth_rad{};
};

enum class AscentSwitch { altitude_lower, altitude_upper, mach_lower, mach_upper, impact, apoapsis };

// Every trajectory.csv column that is not the raw state.
struct AscentDiagnostics {
  double altitude_m = 0;
  double latitude_deg = 0;   // Mars-fixed, spherical (planetocentric)
  double longitude_deg = 0;  // Mars-fixed, east positive, (−180, 180]
  double ground_speed_mps = 0;
  double flight_path_angle_deg = 0;  // of V_G above the local horizontal (90 when V_G = 0)
  double heading_deg = 0;            // of V_G clockwise from north (0 when V_G = 0)
  double mach = 0;
  double dynamic_pressure_pa = 0;
  double drag_n = 0;
  double thrust_n = 0;
  std::string_view phase;  // name of the guidance phase (points into the config)
};

// The event of the impulsive insertion burn (at the coast apoapsis; joined after the other
// actions of the instant with '+' when it happens at an already descending last burnout).
inline constexpr std::string_view insertion_event_name = "apoapsis+insertion";

struct InsertionResult {
  bool feasible = false;       // 2/r − 1/a_target > 0
  double delta_v_mps = 0;      // sqrt(μ (2/r − 1/a_target)) − |v| (Petrovic-LS eq. 6.14, corrected: PL-2)
  double propellant_kg = 0;    // m (1 − exp(−|ΔV|/(g0 Isp))): what the burn needs
  // The burn is made from the propellant on board (above InsertionBurn::dry_mass_kg): with too
  // little, all of it is burned, for a smaller ΔV, and shortfall_kg says how much was missing.
  double shortfall_kg = 0;
  double achieved_delta_v_mps = 0;
  double mass_after_kg = 0;
};

class AscentSystem {
 public:
  static constexpr int N = 7;
  static constexpr int max_switches = 6;
  static constexpr int max_element_groups = 8;  // AscentMode::group_interval
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::position, StateKind::position,
                                                        StateKind::velocity, StateKind::velocity, StateKind::velocity,
                                                        StateKind::mass};
  using Mode = AscentMode;
  using Outcome = AscentOutcome;

  explicit AscentSystem(AscentConfig cfg)
      : cfg_(std::move(cfg)), atm_(cfg_.atmosphere), cd_(cfg_.aerodynamics.drag_coefficient) {
    validate();
    end_burns_at_propellant_exhaustion();
    build_time_events();
    const auto site = frames::cartesian_from_spherical(cfg_.launch.latitude_deg * constants::deg,
                                                       cfg_.launch.longitude_deg * constants::deg,
                                                       cfg_.launch.altitude_m, cfg_.body.reference_radius_m);
    pad_r_ = site;
  }

  // The configuration as flown: burns ended where their stage's propellant runs out.
  const AscentConfig& config() const { return cfg_; }
  const models::Atmosphere& atmosphere() const { return atm_; }
  const models::DragCoefficient& drag_coefficient() const { return cd_; }
  const std::vector<double>& time_events() const { return events_; }

  // On the pad at t = 0 with V_G = 0: v = Ω × r, m = GLOM.
  std::array<double, N> initial_state() const {
    const auto v = frames::rotation_velocity(pad_r_, cfg_.body.rotation_rate_radps);
    return {pad_r_.x, pad_r_.y, pad_r_.z, v.x, v.y, v.z, cfg_.initial_mass_kg};
  }

  Mode initial_mode(double t, const double* x) const {
    Mode m;
    refresh_time_dependent(t, m);
    m.next_event = static_cast<int>(std::upper_bound(events_.begin(), events_.end(), t + time_tolerance(t)) - events_.begin());
    m.atmosphere_section = atm_.section_at(altitude(x));
    m.cd_segment = cd_.depends_on_mach() ? cd_.segment_at(mach_number(x, m.atmosphere_section)) : 0;
    m.coast_to_apoapsis = coast_to_apoapsis_at(t, m);
    return m;
  }

  // What is already under way at the start, as events (name, detail): a burn that ignites at t,
  // such as stage 1 on the pad. Later ignitions are time events (on_time_event).
  std::vector<std::pair<std::string, std::string>> start_events(double /*t*/, const Mode& m) const {
    std::vector<std::pair<std::string, std::string>> e;
    if (m.burn >= 0) e.emplace_back("ignition", "stage " + stage_label(m.stage));
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g)
      if (m.groups >> g & 1u) e.emplace_back("ignition", group_label(g));
    return e;
  }

  // ---- right-hand side ------------------------------------------------------------------------
  template <class S>
  void rhs(const S& t, const S* x, S* dxdt, const Mode& m) const {
    rhs(t, x, dxdt, m, static_cast<const AscentPhaseValues<S>*>(nullptr));
  }
  // The same with the current phase's own thrust and constant angles taken from `phase` instead
  // of the configuration (nullptr: the configuration's): the sensitivity pass passes them as dual
  // numbers carrying their derivatives with respect to the parameters (mission/ascent_sensitivity.hpp).
  template <class S>
  void rhs(const S& t, const S* x, S* dxdt, const Mode& m, const AscentPhaseValues<S>* phase) const {
    const Vec3<S> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    const S& mass = x[6];
    Vec3<S> a = models::gravity_acceleration(r, cfg_.body.gravity);
    const bool thrusting = m.burn >= 0 || m.groups != 0;
    const bool need_vg = m.drag_on || (thrusting && needs_ground_velocity(m));
    if (need_vg) {
      const Vec3<S> vg = frames::ground_velocity(r, v, cfg_.body.rotation_rate_radps);
      const S vgs = sm::sqrt(squared_norm(vg));
      if (m.drag_on) {
        const S h = norm(r) - cfg_.body.reference_radius_m;
        const S rho = atm_.density(h, m.atmosphere_section);
        S cdv = S(cd_.constant_value(m.cd_segment));
        if (!cd_.is_constant(m.cd_segment)) cdv = cd_.value(vgs / atm_.speed_of_sound(h, m.atmosphere_section), m.cd_segment);
        a += models::drag_acceleration(vg, vgs, rho, cdv, reference_area_m2(m), mass);
      }
      if (thrusting) add_thrust(t, r, vg, vgs, mass, m, a, dxdt[6], phase);
    } else if (thrusting) {
      // vertical / angles laws: V_G is not used (r stands in for it, never read)
      add_thrust(t, r, r, S(0.0), mass, m, a, dxdt[6], phase);
    }
    if (!thrusting) dxdt[6] = S(0.0);
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = a.x;
    dxdt[4] = a.y;
    dxdt[5] = a.z;
  }

  // ---- switching functions --------------------------------------------------------------------
  int switch_layout(const Mode& m, AscentSwitch* out) const {
    int n = 0;
    if (m.atmosphere_section > 0) out[n++] = AscentSwitch::altitude_lower;
    if (m.atmosphere_section < atm_.num_sections() - 1) out[n++] = AscentSwitch::altitude_upper;
    if (m.drag_on) {
      if (m.cd_segment > 0) out[n++] = AscentSwitch::mach_lower;
      if (m.cd_segment < cd_.num_segments() - 1) out[n++] = AscentSwitch::mach_upper;
    }
    if (cfg_.end.stop_at_impact) out[n++] = AscentSwitch::impact;
    if (m.coast_to_apoapsis) out[n++] = AscentSwitch::apoapsis;
    return n;
  }
  int num_switches(const Mode& m) const {
    std::array<AscentSwitch, max_switches> k{};
    return switch_layout(m, k.data());
  }

  template <class S>
  void switching(const S& /*t*/, const S* x, const Mode& m, S* g) const {
    std::array<AscentSwitch, max_switches> kinds{};
    const int n = switch_layout(m, kinds.data());
    const Vec3<S> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    const S h = norm(r) - cfg_.body.reference_radius_m;
    for (int i = 0; i < n; ++i) {
      switch (kinds[i]) {
        case AscentSwitch::altitude_lower: g[i] = (h - atm_.lower_boundary_m(m.atmosphere_section)) * 1e-3; break;
        case AscentSwitch::altitude_upper: g[i] = (h - atm_.upper_boundary_m(m.atmosphere_section)) * 1e-3; break;
        case AscentSwitch::mach_lower:
        case AscentSwitch::mach_upper: {
          const double mk = kinds[i] == AscentSwitch::mach_lower ? cd_.lower_mach(m.cd_segment) : cd_.upper_mach(m.cd_segment);
          const Vec3<S> vg = frames::ground_velocity(r, v, cfg_.body.rotation_rate_radps);
          g[i] = squared_norm(vg) / atm_.speed_of_sound_squared(h, m.atmosphere_section) - mk * mk;
          break;
        }
        case AscentSwitch::impact: g[i] = (h - (cfg_.launch.altitude_m - cfg_.end.impact_margin_m)) * 1e-3; break;
        case AscentSwitch::apoapsis: g[i] = dot(r, v) / cfg_.body.reference_radius_m; break;
      }
    }
  }

  // ---- events ---------------------------------------------------------------------------------
  // The Mode remembers which time events have been handled, so an event is processed exactly
  // once even when the integrator's clock is a few ulps off the event instant.
  double next_time_event(double /*t*/, const Mode& m) const {
    return m.next_event < static_cast<int>(events_.size()) ? events_[m.next_event] : never;
  }

  // Handles the time event events_[m.next_event] (the instant next_time_event returned); the
  // passed t is only expected to be that instant up to rounding.
  EventAction on_time_event(double /*t*/, double* x, Mode& m) const {
    EventAction act;
    if (m.next_event >= static_cast<int>(events_.size())) {
      act.record = false;
      return act;
    }
    const double t = events_[m.next_event++];
    const double tt = time_tolerance(t);
    for (const auto& sep : cfg_.separations) {
      if (std::abs(sep.time_s - t) <= tt) {
        x[6] -= cfg_.stages[sep.stage].inert_mass_kg;
        act.add({event_kind(Ev::staging), sep.stage, 0, cfg_.stages[sep.stage].inert_mass_kg});
      }
    }
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g) {
      if (std::abs(cfg_.element_groups[g].end_s() - t) > tt) continue;
      x[6] -= jettison_[g];
      act.add({event_kind(Ev::jettison), g, 0, jettison_[g]});
    }
    const Mode before = m;
    refresh_time_dependent(t, m);
    if (before.burn >= 0 && before.burn != m.burn)
      act.add({event_kind(Ev::burnout), cfg_.burns[before.burn].stage, exhausted_[before.burn] ? 1 : 0});
    if (m.burn >= 0 && before.burn != m.burn) act.add({event_kind(Ev::ignition), m.stage});
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g) {
      const bool was = before.groups >> g & 1u, is = m.groups >> g & 1u;
      if (was && !is) act.add({event_kind(Ev::group_burnout), g});
      if (is && !was) act.add({event_kind(Ev::group_ignition), g});
    }
    if (m.phase != before.phase) act.add({event_kind(Ev::phase), before.phase, m.phase});
    if (m.drag_on && !before.drag_on) act.add({event_kind(Ev::drag_on)});
    if (m.drag_on) m.cd_segment = cd_.segment_at(mach_number(x, m.atmosphere_section));
    if (std::abs(t - cfg_.end.end_time_s) <= tt) {
      act.add({event_kind(Ev::end)});
      act.terminate = true;
      return act;
    }
    m.coast_to_apoapsis = coast_to_apoapsis_at(t, m);
    if (m.coast_to_apoapsis && !before.coast_to_apoapsis) {
      const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
      if (dot(r, v) <= 0.0) {  // already descending at the last burnout: apoapsis is now
        act.add(apoapsis_fact(x, true));
        act.terminate = true;
      }
    }
    if (act.num_facts == 0) act.record = false;
    return act;
  }

  EventAction on_switch(int i, int direction, double /*t*/, double* x, Mode& m) const {
    std::array<AscentSwitch, max_switches> kinds{};
    const int n = switch_layout(m, kinds.data());
    EventAction act;
    if (i < 0 || i >= n) {
      act.record = false;
      return act;
    }
    const AscentSwitch k = kinds[i];
    if ((k == AscentSwitch::altitude_upper && direction > 0) || (k == AscentSwitch::altitude_lower && direction < 0)) {
      const double b = direction > 0 ? atm_.upper_boundary_m(m.atmosphere_section) : atm_.lower_boundary_m(m.atmosphere_section);
      const int from = m.atmosphere_section;
      m.atmosphere_section += direction > 0 ? 1 : -1;
      // T jumps here: re-evaluate Mach with the new section before choosing the C_D segment.
      if (m.drag_on && cd_.depends_on_mach()) m.cd_segment = cd_.segment_at(mach_number(x, m.atmosphere_section));
      act.add({event_kind(Ev::altitude_section), from, m.atmosphere_section, b});
    } else if ((k == AscentSwitch::mach_upper && direction > 0) || (k == AscentSwitch::mach_lower && direction < 0)) {
      const double mk = direction > 0 ? cd_.upper_mach(m.cd_segment) : cd_.lower_mach(m.cd_segment);
      m.cd_segment += direction > 0 ? 1 : -1;
      act.add({event_kind(Ev::mach_section), 0, direction, mk});
    } else if (k == AscentSwitch::impact && direction < 0) {
      act.add({event_kind(Ev::impact)});
      act.terminate = true;
    } else if (k == AscentSwitch::apoapsis && direction < 0) {
      act.add(apoapsis_fact(x, false));
      act.terminate = true;
    } else {
      act.record = false;  // a grazing or wrong-way crossing: nothing changes
    }
    return act;
  }

  // events.csv text of an event's facts (hybrid_system.hpp event_text): the names joined by '+',
  // the details by "; ". Only observers that write events call it.
  void describe_event(const EventAction& a, std::string* name, std::string* detail) const {
    for (int q = 0; q < a.num_facts; ++q) {
      const EventFact& f = a.facts[static_cast<std::size_t>(q)];
      const Ev kind = static_cast<Ev>(f.kind);
      if (name) {
        if (!name->empty()) *name += '+';
        *name += event_name(kind);
      }
      if (!detail) continue;
      const std::string d = fact_detail(kind, f);
      if (!d.empty()) *detail += detail->empty() ? d : "; " + d;
    }
  }

  // Why x cannot be an ascent state (faster than light, mass not positive), or "": the driver
  // then stops with a numerical failure (ode/diverged.hpp).
  std::string diverged(double /*t*/, const double* x) const {
    if (!(x[6] > 0.0)) return ::fmt::format("mass {:.6g} kg is not positive", x[6]);
    return speed_beyond_light(x[3], x[4], x[5]);
  }

  // ---- outcome (observer hooks, mission/propagation_run.hpp) ----------------------------------
  // An accepted point of the solution (a step start, or the state just before or after an
  // event): the path extrema at it (docs/formulation.md §10). `joined`: the solution is smooth
  // from the previous accepted point to this one.
  void observe_point(double t, const double* x, const Mode& m, bool joined, Outcome& o) const {
    if (!o.track_path) return;
    const bool alt_on = t + time_tolerance(t) >= rise_end_s_;
    const std::array<PathSample, 3> cur = path_sample(t, x, m);
    const std::array<RunningExtremum*, 3> track{&o.max_dynamic_pressure_pa, &o.max_sensed_acceleration_mps2,
                                                alt_on ? &o.min_altitude_after_rise_m : nullptr};
    if (joined && o.has_prev && t > o.t_prev) {
      std::array<double, N> x0{};
      std::copy(o.x_prev.begin(), o.x_prev.end(), x0.begin());
      locate_interior_extrema<N, 3>(
          o.t_prev, x0, o.path_prev, t, cur, track, [&](double tt, const double* xx, double* dx) { rhs(tt, xx, dx, m); },
          [&](double tt, const double* xx) { return path_sample(tt, xx, m); });
    }
    for (int k = 0; k < 3; ++k)
      if (track[k]) track[k]->offer(t, cur[k].f);
    o.has_prev = true;
    o.t_prev = t;
    std::copy(x, x + N, o.x_prev.begin());
    o.path_prev = cur;
  }
  // Dynamic pressure [Pa], sensed (non-gravitational) acceleration [m/s²] and altitude [m] at
  // (t, x) in mode m, each with its rate: forward mode along the flow, (t, x) + ε (1, ẋ).
  std::array<PathSample, 3> path_sample(double t, const double* x, const Mode& m) const {
    std::array<double, N> dx{};
    rhs(t, x, dx.data(), m);
    using D = Dual<1>;
    const D td = D::variable(t, 0);
    std::array<D, N> xd{}, dxd{};
    for (int i = 0; i < N; ++i) {
      xd[i] = D(x[i]);
      xd[i].d[0] = dx[i];
    }
    rhs(td, xd.data(), dxd.data(), m);
    const Vec3<D> r{xd[0], xd[1], xd[2]}, v{xd[3], xd[4], xd[5]};
    const Vec3<D> sensed = Vec3<D>{dxd[3], dxd[4], dxd[5]} - models::gravity_acceleration(r, cfg_.body.gravity);
    const D acc = sm::sqrt(squared_norm(sensed));
    const D h = norm(r) - cfg_.body.reference_radius_m;
    D q(0.0);
    if (atm_.has_density())
      q = models::dynamic_pressure(atm_.density(h, m.atmosphere_section),
                                   squared_norm(frames::ground_velocity(r, v, cfg_.body.rotation_rate_radps)));
    return {PathSample{q.v, q.d[0]}, PathSample{acc.v, acc.d[0]}, PathSample{h.v, h.d[0]}};
  }
  // The facts of an event (x_before: the state just before it) into the outcome.
  void observe_event(const EventAction& a, const double* x_before, Outcome& o) const {
    for (int q = 0; q < a.num_facts; ++q) {
      const EventFact& f = a.facts[static_cast<std::size_t>(q)];
      switch (static_cast<Ev>(f.kind)) {
        case Ev::end: o.end = AscentEnd::end_time; break;
        case Ev::impact: o.end = AscentEnd::impact; break;
        case Ev::apoapsis:
        case Ev::insertion:
          o.end = static_cast<Ev>(f.kind) == Ev::apoapsis ? AscentEnd::apoapsis
                  : f.i == 1                            ? AscentEnd::insertion_unreachable
                  : f.i == 2                            ? AscentEnd::insertion_short
                                                        : AscentEnd::insertion;
          o.descending = f.j == 1;
          o.has_pre_burn = x_before != nullptr;
          if (x_before) std::copy(x_before, x_before + N, o.pre_burn_x.begin());
          break;
        default: break;
      }
    }
  }
  // Start of the first guidance phase that is not a vertical rise (never: all are).
  double rise_end_s() const { return rise_end_s_; }

  // ---- insertion and diagnostics ---------------------------------------------------------------
  // End of the last burn [s]: the final coast (to the apoapsis, when asked for) starts here.
  double last_burnout_s() const { return last_burnout_; }

  InsertionResult insertion_at(const double* x) const {
    InsertionResult res;
    const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    const double mu = cfg_.body.gravity.mu;
    const double a_t = cfg_.insertion.target_semi_major_axis_m(cfg_.body.reference_radius_m);
    const double rn = norm(r);
    res.feasible = (2.0 / rn - 1.0 / a_t) > 0.0;
    if (!res.feasible) return res;
    res.delta_v_mps = elements::insertion_delta_v(rn, norm(v), a_t, mu);
    res.propellant_kg = models::propellant_for_delta_v(x[6], res.delta_v_mps, insertion_isp());
    res.achieved_delta_v_mps = res.delta_v_mps;
    res.mass_after_kg = x[6] - res.propellant_kg;
    const double dry = cfg_.insertion.dry_mass_kg;
    if (dry > 0.0 && res.mass_after_kg < dry) {
      const double m_after = std::min(x[6], dry);
      res.shortfall_kg = res.propellant_kg - (x[6] - m_after);
      res.achieved_delta_v_mps = std::copysign(models::delta_v_from_masses(x[6], m_after, insertion_isp()), res.delta_v_mps);
      res.mass_after_kg = m_after;
      // A reserve sized to the burn meets it to round-off (loaded vs integrated propellant): a
      // shortfall below 1e-9 of the mass is that, not a lack of propellant.
      if (res.shortfall_kg <= 1e-9 * x[6]) res.shortfall_kg = 0.0;
    }
    return res;
  }

  AscentDiagnostics diagnose(double t, const double* x, const Mode& m) const {
    AscentDiagnostics d;
    const double w = cfg_.body.rotation_rate_radps;
    const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    const auto sp = frames::spherical_from_cartesian(frames::inertial_to_fixed(r, t, w), cfg_.body.reference_radius_m);
    d.altitude_m = sp.altitude_m;
    d.latitude_deg = sp.latitude_rad / constants::deg;
    d.longitude_deg = sp.longitude_rad / constants::deg;
    const Vec3<double> vg = frames::ground_velocity(r, v, w);
    d.ground_speed_mps = norm(vg);
    if (d.ground_speed_mps > 0.0) {
      d.flight_path_angle_deg = elements::flight_path_angle(r, vg) / constants::deg;
      d.heading_deg = elements::heading(r, vg) / constants::deg;
    } else {
      d.flight_path_angle_deg = 90.0;  // on the pad: vertical rise convention (Petrovic-LS §6.3.1)
      d.heading_deg = 0.0;
    }
    const double rho = atm_.density(d.altitude_m, m.atmosphere_section);
    // Without a speed of sound (no atmosphere, or no temperature) Mach is undefined: 0.
    if (atm_.has_speed_of_sound()) d.mach = d.ground_speed_mps / atm_.speed_of_sound(d.altitude_m, m.atmosphere_section);
    d.dynamic_pressure_pa = models::dynamic_pressure(rho, d.ground_speed_mps * d.ground_speed_mps);
    if (m.drag_on) d.drag_n = d.dynamic_pressure_pa * cd_.value(d.mach, m.cd_segment) * reference_area_m2(m);
    if (m.burn >= 0) d.thrust_n = thrust_magnitude(t, m);
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g)
      if (m.groups >> g & 1u) d.thrust_n += group_thrust(g, t, m);
    if (const double ae = exit_area_m2(m); ae > 0.0 && atm_.has_density())
      d.thrust_n -= atm_.pressure(d.altitude_m, m.atmosphere_section) * ae;
    d.phase = cfg_.phases[m.phase].name;
    return d;
  }

  // Key of the equations a mode selects (for per-mode tape caches, e.g. taylor::TaylorSystem):
  // everything in the Mode except the time-event bookkeeping, without padding bytes.
  std::array<int, 20> tape_key(const Mode& m) const {
    std::array<int, 20> k{m.phase, m.burn, m.stage, m.thrust_interval, m.elevation_segment, m.azimuth_segment, m.atmosphere_section,
                          m.cd_segment, m.drag_on ? 1 : 0, m.coast_to_apoapsis ? 1 : 0, m.stack, static_cast<int>(m.groups)};
    for (int g = 0; g < max_element_groups; ++g) k[12 + g] = m.groups >> g & 1u ? m.group_interval[g] : 0;
    return k;
  }

  // Drag reference area [m²]: the lowest attached stage's own, else the vehicle's.
  double reference_area_m2(const Mode& m) const {
    const auto& st = cfg_.stages;
    if (m.stack >= 0 && m.stack < static_cast<int>(st.size()) && st[m.stack].reference_area_m2) return *st[m.stack].reference_area_m2;
    return cfg_.aerodynamics.reference_area_m2;
  }

  std::string_view phase_name(const Mode& m) const { return cfg_.phases[m.phase].name; }
  // The "above 320 km" flag of the mars_gram_2005_fit: its last section is the continuation.
  bool above_fit_limit(const Mode& m) const {
    return cfg_.atmosphere.kind == models::AtmosphereKind::mars_gram_2005_fit && m.atmosphere_section == atm_.num_sections() - 1;
  }
  double altitude(const double* x) const { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - cfg_.body.reference_radius_m; }
  double mach_number(const double* x, int section) const {
    const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
    return norm(frames::ground_velocity(r, v, cfg_.body.rotation_rate_radps)) / atm_.speed_of_sound(altitude(x), section);
  }
  double insertion_isp() const {
    const int s = cfg_.insertion.stage >= 0 ? cfg_.insertion.stage : static_cast<int>(cfg_.stages.size()) - 1;
    const auto& st = cfg_.stages[s];
    if (st.isp_s > 0) return st.isp_s;
    return st.table.isp_s.empty() ? 0.0 : st.table.isp_s.back();
  }

  // Two instants closer than this are one event (build_time_events, on_time_event).
  static double time_tolerance(double t) { return 1e-11 * std::max(1.0, std::abs(t)); }

 private:

  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
  }
  std::string stage_label(int s) const {
    return cfg_.stages[s].name.empty() ? std::to_string(s + 1) : cfg_.stages[s].name;
  }
  // The kinds of EventFact an ascent reports (EventFact::kind), and their events.csv names.
  enum class Ev {
    staging, burnout, ignition, phase, drag_on, end, altitude_section, mach_section, impact, apoapsis, insertion,
    jettison, group_burnout, group_ignition
  };
  static int event_kind(Ev e) { return static_cast<int>(e); }
  static std::string_view event_name(Ev e) {
    switch (e) {
      case Ev::staging: return "staging";
      case Ev::burnout: return "burnout";
      case Ev::ignition: return "ignition";
      case Ev::phase: return "phase";
      case Ev::drag_on: return "drag_on";
      case Ev::end: return "end";
      case Ev::altitude_section: return "altitude_section";
      case Ev::mach_section: return "mach_section";
      case Ev::impact: return "impact";
      case Ev::apoapsis: return "apoapsis";
      case Ev::insertion: return insertion_event_name;
      case Ev::jettison: return "jettison";
      case Ev::group_burnout: return "burnout";
      case Ev::group_ignition: return "ignition";
    }
    return "event";
  }
  // Fact fields: staging i = stage, a = inert mass; burnout i = stage, j = 1 when the propellant
  // ran out; ignition i = stage; phase i → j; altitude_section i → j at a = boundary [m];
  // mach_section a = knot, j = direction; apoapsis a = altitude [m]; insertion i = 1 unreachable,
  // 2 short of propellant, a = achieved ΔV, b = propellant used, c = ΔV and d = propellant needed;
  // apoapsis and insertion j = 1: already descending at the last burnout; jettison,
  // group_burnout, group_ignition i = element group, jettison a = mass dropped [kg].
  std::string fact_detail(Ev kind, const EventFact& f) const {
    const char* note = f.j == 1 ? " (already descending at burnout)" : "";
    switch (kind) {
      case Ev::staging: return "stage " + stage_label(f.i) + " inert " + fmt(f.a) + " kg";
      case Ev::burnout: return "stage " + stage_label(f.i) + (f.j == 1 ? " (propellant exhausted)" : "");
      case Ev::ignition: return "stage " + stage_label(f.i);
      case Ev::phase: return cfg_.phases[f.i].name + " -> " + cfg_.phases[f.j].name;
      case Ev::drag_on: return "";
      case Ev::end: return "end time";
      case Ev::altitude_section:
        return "h=" + fmt(f.a * 1e-3) + " km " + (f.j > f.i ? "rising" : "falling") + ", section " + std::to_string(f.i) +
               "->" + std::to_string(f.j);
      case Ev::mach_section: return "M=" + fmt(f.a) + (f.j > 0 ? " rising" : " falling");
      case Ev::impact: return "altitude below the pad";
      case Ev::apoapsis: return "r=" + fmt(f.a * 1e-3) + " km" + note;
      case Ev::insertion: {
        if (f.i == 1) return std::string("target orbit unreachable from apoapsis") + note;
        std::string d = "dv=" + fmt(f.a) + " m/s propellant=" + fmt(f.b) + " kg";
        if (f.i == 2) d += " (short of propellant: needed dv=" + fmt(f.c) + " m/s, " + fmt(f.d) + " kg)";
        return d + note;
      }
      case Ev::jettison: return group_label(f.i) + " " + fmt(f.a) + " kg";
      case Ev::group_burnout:
      case Ev::group_ignition: return group_label(f.i);
    }
    return "";
  }
  std::string group_label(int g) const {
    const auto& eg = cfg_.element_groups[g];
    return "group " + (eg.name.empty() ? std::to_string(g + 1) : eg.name) + " (" + std::to_string(eg.count) + ")";
  }
  // Thrust of all elements of group g [N].
  template <class S>
  S group_thrust(int g, const S& t, const Mode& m) const {
    const auto& eg = cfg_.element_groups[g];
    return static_cast<double>(eg.count) * models::stage_thrust(eg.element, t - eg.start_s, m.group_interval[g]);
  }

  // Nozzle exit area of everything burning in mode m [m²] (vacuum-form engines, models/propulsion.hpp).
  double exit_area_m2(const Mode& m) const {
    double ae = m.burn >= 0 ? cfg_.stages[m.stage].nozzle_exit_area_m2 : 0.0;
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g)
      if (m.groups >> g & 1u) ae += cfg_.element_groups[g].count * cfg_.element_groups[g].element.nozzle_exit_area_m2;
    return ae;
  }

  bool needs_ground_velocity(const Mode& m) const {
    const auto law = cfg_.phases[m.phase].law;
    return law == models::SteeringLaw::along_ground_velocity || law == models::SteeringLaw::gimbal;
  }

  double thrust_magnitude(double t, const Mode& m) const {
    const auto& ph = cfg_.phases[m.phase];
    if (ph.thrust_n) return *ph.thrust_n;
    const auto& b = cfg_.burns[m.burn];
    return b.throttle * models::stage_thrust(cfg_.stages[m.stage], t - b.start_s, m.thrust_interval);
  }

  template <class S>
  void add_thrust(const S& t, const Vec3<S>& r, const Vec3<S>& vg, const S& vgs, const S& mass, const Mode& m, Vec3<S>& a,
                  S& mdot, const AscentPhaseValues<S>* phase) const {
    const auto& ph = cfg_.phases[m.phase];
    // The burning stage (a phase's own thrust is absolute; the burn's throttle scales the
    // stage's, ×1 folds away) plus every burning element group, each with its own Isp.
    S thrust = S(0.0), flow = S(0.0);
    bool any = false;
    if (m.burn >= 0) {
      const auto& st = cfg_.stages[m.stage];
      const auto& b = cfg_.burns[m.burn];
      const S tau = t - b.start_s;
      thrust = ph.thrust_n ? (phase ? phase->thrust_n : S(*ph.thrust_n)) : b.throttle * models::stage_thrust(st, tau, m.thrust_interval);
      flow = models::mass_flow(thrust, models::stage_isp(st, tau, m.thrust_interval));
      any = true;
    }
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g) {
      if (!(m.groups >> g & 1u)) continue;
      const auto& eg = cfg_.element_groups[g];
      const S tg = group_thrust(g, t, m);
      const S fg = models::mass_flow(tg, models::stage_isp(eg.element, t - eg.start_s, m.group_interval[g]));
      thrust = any ? thrust + tg : tg;
      flow = any ? flow + fg : fg;
      any = true;
    }
    // Vacuum-form engines: the mass flow above is the vacuum one; the back-pressure p(h)·A_e
    // comes off the delivered thrust only (in vacuum p = 0: nothing to subtract).
    if (const double ae = exit_area_m2(m); ae > 0.0 && atm_.has_density())
      thrust = thrust - atm_.pressure(norm(r) - cfg_.body.reference_radius_m, m.atmosphere_section) * ae;
    Vec3<S> u;
    auto elevation = [&] { return phase ? phase->elevation_rad : ph.elevation.value_rad(t, m.elevation_segment); };
    auto azimuth = [&] { return phase ? phase->azimuth_rad : ph.azimuth.value_rad(t, m.azimuth_segment); };
    switch (ph.law) {
      case models::SteeringLaw::vertical: u = models::thrust_direction_vertical(r); break;
      case models::SteeringLaw::angles: u = models::thrust_direction_angles(r, elevation(), azimuth()); break;
      case models::SteeringLaw::along_ground_velocity: u = models::thrust_direction_along(vg, vgs); break;
      case models::SteeringLaw::linear_tangent:
        u = models::thrust_direction_linear_tangent(r, ph.tan_a + ph.tan_b_per_s * (t - ph.start_s), azimuth());
        break;
      case models::SteeringLaw::gimbal: u = models::thrust_direction_gimbal(r, vg, vgs, elevation(), azimuth()); break;
    }
    a += u * (thrust / mass);
    mdot = -flow;
  }

  // Phase, burn, table interval, angle segments and drag flag valid just after time t.
  void refresh_time_dependent(double t, Mode& m) const {
    const double te = t + time_tolerance(t);
    m.phase = 0;
    for (int i = 0; i < static_cast<int>(cfg_.phases.size()); ++i)
      if (cfg_.phases[i].start_s <= te) m.phase = i;
    const auto& ph = cfg_.phases[m.phase];
    m.elevation_segment = ph.elevation.segment_at(te);
    m.azimuth_segment = ph.azimuth.segment_at(te);
    m.burn = -1;
    m.stage = -1;
    m.thrust_interval = 0;
    for (int i = 0; i < static_cast<int>(cfg_.burns.size()); ++i) {
      const auto& b = cfg_.burns[i];
      if (b.start_s <= te && te < b.start_s + b.duration_s) {
        m.burn = i;
        m.stage = b.stage;
        m.thrust_interval = models::thrust_interval_at(cfg_.stages[b.stage], te - b.start_s);
        if (m.thrust_interval < 0 && !cfg_.phases[m.phase].thrust_n) {  // outside the table: no thrust
          m.burn = -1;
          m.stage = -1;
          m.thrust_interval = 0;
        }
      }
    }
    m.drag_on = cfg_.drag_enabled && te >= cfg_.drag_start_s;
    m.groups = 0;
    m.group_interval.fill(0);
    for (int g = 0; g < static_cast<int>(cfg_.element_groups.size()); ++g) {
      const auto& eg = cfg_.element_groups[g];
      if (!(eg.start_s <= te && te < eg.end_s())) continue;
      const int k = models::thrust_interval_at(eg.element, te - eg.start_s);
      if (k < 0) continue;  // outside its table: no thrust
      m.groups |= 1u << g;
      m.group_interval[g] = k;
    }
    m.stack = 0;
    while (m.stack < static_cast<int>(cfg_.stages.size()) &&
           std::any_of(cfg_.separations.begin(), cfg_.separations.end(),
                       [&](const auto& sep) { return sep.stage == m.stack && sep.time_s <= te; }))
      ++m.stack;
  }

  bool coast_to_apoapsis_at(double t, const Mode& m) const {
    if (!(cfg_.end.stop_at_apoapsis || cfg_.insertion.enabled) || m.burn >= 0 || m.groups != 0) return false;
    return t + time_tolerance(t) >= last_burnout_;
  }

  // The apoapsis stop, with the insertion burn applied to x when it is enabled.
  EventFact apoapsis_fact(double* x, bool descending) const {
    const int note = descending ? 1 : 0;
    if (!cfg_.insertion.enabled) return {event_kind(Ev::apoapsis), 0, note, altitude(x)};
    const InsertionResult ins = insertion_at(x);
    if (!ins.feasible) return {event_kind(Ev::insertion), 1, note};
    Vec3<double> v{x[3], x[4], x[5]};
    v += v * (ins.achieved_delta_v_mps / norm(v));
    x[3] = v.x;
    x[4] = v.y;
    x[5] = v.z;
    x[6] = ins.mass_after_kg;
    return {event_kind(Ev::insertion), ins.shortfall_kg > 0.0 ? 2 : 0, note, ins.achieved_delta_v_mps,
            ins.propellant_kg - ins.shortfall_kg, ins.delta_v_mps, ins.propellant_kg};
  }

  void validate() const {
    auto fail = [](const std::string& msg) { throw std::invalid_argument("ascent config: " + msg); };
    if (!(cfg_.initial_mass_kg > 0)) fail("initial_mass_kg must be > 0");
    if (cfg_.phases.empty()) fail("phases: at least one guidance phase is required");
    if (cfg_.phases.front().start_s != 0.0) fail("phases[0].start_s must be 0");
    const int ns = static_cast<int>(cfg_.stages.size());
    for (const auto& s : cfg_.stages) models::validate_stage(s);
    for (std::size_t i = 0; i < cfg_.phases.size(); ++i) {
      const auto& p = cfg_.phases[i];
      const std::string where = "phases[" + std::to_string(i) + "] '" + p.name + "'";
      if (i > 0 && !(p.start_s > cfg_.phases[i - 1].start_s)) fail(where + ": start_s must increase strictly");
      if (p.law == models::SteeringLaw::angles || p.law == models::SteeringLaw::gimbal) {
        p.elevation.validate(where + " elevation");
        p.azimuth.validate(where + " azimuth");
      }
      if (p.law == models::SteeringLaw::linear_tangent) {
        p.azimuth.validate(where + " azimuth");
        if (!std::isfinite(p.tan_a) || !std::isfinite(p.tan_b_per_s)) fail(where + ": tan_a and tan_b_per_s must be finite");
      }
      if (p.thrust_n && !(*p.thrust_n >= 0)) fail(where + ": thrust_n must be ≥ 0");
    }
    std::vector<models::Burn> sorted = cfg_.burns;
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      const auto& b = sorted[i];
      if (b.stage < 0 || b.stage >= ns) fail("burns: stage index out of range");
      if (!(b.start_s >= 0) || !(b.duration_s >= 0)) fail("burns: start_s and duration_s must be ≥ 0");
      if (!(b.throttle > 0 && b.throttle <= 1)) fail("burns: throttle must be in (0, 1]");
      if (i > 0 && b.start_s < sorted[i - 1].start_s + sorted[i - 1].duration_s) fail("burns: burns overlap");
      for (const auto& sep : cfg_.separations)
        if (sep.stage == b.stage && sep.time_s < b.start_s + b.duration_s) fail("separations: stage separated before its burn ends");
    }
    double dropped = 0;
    for (const auto& sep : cfg_.separations) {
      if (sep.stage < 0 || sep.stage >= ns) fail("separations: stage index out of range");
      dropped += cfg_.stages[sep.stage].inert_mass_kg;
    }
    if (static_cast<int>(cfg_.element_groups.size()) > max_element_groups)
      fail("at most " + std::to_string(max_element_groups) + " element groups");
    for (const auto& g : cfg_.element_groups) {
      models::validate_group(g);
      dropped += models::jettison_mass_kg(g);
    }
    if (!(dropped < cfg_.initial_mass_kg)) fail("separations drop more than the initial mass");
    // V_G = 0 on the pad: laws that divide by |V_G| cannot fly the first phase from lift-off.
    const auto law0 = cfg_.phases.front().law;
    const bool burn_at_zero =
        std::any_of(cfg_.burns.begin(), cfg_.burns.end(), [](const auto& b) { return b.start_s == 0.0; }) ||
        std::any_of(cfg_.element_groups.begin(), cfg_.element_groups.end(), [](const auto& g) { return g.start_s == 0.0; });
    if (burn_at_zero && (law0 == models::SteeringLaw::along_ground_velocity || law0 == models::SteeringLaw::gimbal))
      fail("phases[0] cannot steer along V_G (V_G = 0 on the pad): start with a vertical or angles phase");
    if (cfg_.insertion.enabled) {
      if (ns == 0) fail("insertion needs a stage for its Isp");
      if (cfg_.insertion.stage >= ns) fail("insertion.stage out of range");
      if (!(cfg_.insertion.target_apoapsis_altitude_m >= cfg_.insertion.target_periapsis_altitude_m))
        fail("insertion: target apoapsis below target periapsis");
      if (!(insertion_isp() > 0)) fail("insertion: the stage has no positive Isp");
    }
    if (!(cfg_.end.impact_margin_m > 0)) fail("end.impact_margin_m must be > 0");
    if (cfg_.drag_enabled && cd_.depends_on_mach() && !atm_.has_speed_of_sound())
      fail("a C_D(Mach) table needs an atmosphere with a temperature (speed of sound)");
    for (const auto& st : cfg_.stages)
      if (st.reference_area_m2 && !(*st.reference_area_m2 >= 0)) fail("stage '" + st.name + "': reference area must be ≥ 0");
    validate_back_pressure();
    if (!(cfg_.drag_start_s >= 0)) fail("drag_start_s must be ≥ 0");
  }

  // Vacuum-form engines need p(h), and must deliver thrust on the pad, where p is largest (it
  // decreases with altitude in every model): throttle × T_vac − p_pad·A_e > 0.
  void validate_back_pressure() const {
    auto fail = [](const std::string& msg) { throw std::invalid_argument("ascent config: " + msg); };
    bool any = false;
    for (const auto& st : cfg_.stages) any = any || st.nozzle_exit_area_m2 > 0;
    for (const auto& g : cfg_.element_groups) any = any || g.element.nozzle_exit_area_m2 > 0;
    if (!any) return;
    if (!atm_.has_pressure()) fail("a nozzle exit area needs the ambient pressure: the atmosphere table has no pressure column");
    const double h = cfg_.launch.altitude_m;
    const double p = atm_.has_density() ? atm_.pressure(h, atm_.section_at(h)) : 0.0;
    for (const auto& b : cfg_.burns) {
      const auto& st = cfg_.stages[b.stage];
      if (st.nozzle_exit_area_m2 > 0 && !(models::delivered_thrust_n(st, b.throttle, p) > 0))
        fail("stage '" + st.name + "' delivers no thrust on the pad: throttle × vacuum thrust " + fmt(b.throttle * st.thrust_n) +
             " N − pad pressure " + fmt(p) + " Pa × exit area " + fmt(st.nozzle_exit_area_m2) + " m² ≤ 0");
    }
    for (const auto& g : cfg_.element_groups)
      if (g.element.nozzle_exit_area_m2 > 0 && !(models::delivered_thrust_n(g.element, 1.0, p) > 0))
        fail("element group '" + g.name + "' delivers no thrust on the pad: vacuum thrust " + fmt(g.element.thrust_n) +
             " N − pad pressure " + fmt(p) + " Pa × exit area " + fmt(g.element.nozzle_exit_area_m2) + " m² ≤ 0");
  }

  // A stage with loaded propellant burns until it is used up: the burn that would use more ends
  // at the instant the last of it is gone (a time event, as ṁ depends on time only), and its
  // later burns are dropped. exhausted_[i]: burn i ends because the propellant is used up.
  void end_burns_at_propellant_exhaustion() {
    std::vector<int> order(cfg_.burns.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return cfg_.burns[a].start_s < cfg_.burns[b].start_s; });
    std::vector<char> exhausted(cfg_.burns.size(), 0), dropped(cfg_.burns.size(), 0);
    for (std::size_t s = 0; s < cfg_.stages.size(); ++s) {
      if (!cfg_.stages[s].propellant_kg) continue;
      double left = *cfg_.stages[s].propellant_kg;
      for (int i : order) {
        auto& b = cfg_.burns[i];
        if (b.stage != static_cast<int>(s)) continue;
        if (!(left > 0)) {
          dropped[i] = 1;
          continue;
        }
        const double need = burn_propellant_kg(cfg_, b, b.start_s + b.duration_s);
        if (need <= left) {
          left -= need;
          continue;
        }
        b.duration_s = burn_exhaustion_s(cfg_, b, left) - b.start_s;
        exhausted[i] = 1;
        left = 0;
      }
    }
    std::vector<models::Burn> kept;
    for (std::size_t i = 0; i < cfg_.burns.size(); ++i) {
      if (dropped[i]) continue;
      kept.push_back(cfg_.burns[i]);
      exhausted_.push_back(exhausted[i] != 0);
    }
    cfg_.burns = std::move(kept);
  }

  // When a burn's thrust really ends: its nominal end, or the end of its stage's thrust table
  // if that comes first and no guidance phase with its own thrust keeps it burning after it
  // (refresh_time_dependent) — so that the coast to the apoapsis starts at the actual burnout.
  double thrust_end(const models::Burn& b) const {
    const double end = b.start_s + b.duration_s;
    const auto& st = cfg_.stages[b.stage];
    if (!st.has_table()) return end;
    const double table_end = b.start_s + st.table.time_s.back();
    if (!(table_end < end)) return end;
    for (std::size_t i = 0; i < cfg_.phases.size(); ++i) {
      const double p0 = cfg_.phases[i].start_s;
      const double p1 = i + 1 < cfg_.phases.size() ? cfg_.phases[i + 1].start_s : never;
      if (cfg_.phases[i].thrust_n && p1 > table_end && p0 < end) return end;
    }
    return table_end;
  }

  void build_time_events() {
    std::vector<double> ev;
    last_burnout_ = 0;
    rise_end_s_ = never;
    for (const auto& p : cfg_.phases)
      if (p.law != models::SteeringLaw::vertical) {
        rise_end_s_ = p.start_s;
        break;
      }
    for (std::size_t i = 0; i < cfg_.phases.size(); ++i) {
      const auto& p = cfg_.phases[i];
      const double t0 = p.start_s;
      const double t1 = i + 1 < cfg_.phases.size() ? cfg_.phases[i + 1].start_s : never;
      if (t0 > 0) ev.push_back(t0);
      if (p.law == models::SteeringLaw::angles || p.law == models::SteeringLaw::gimbal ||
          p.law == models::SteeringLaw::linear_tangent) {
        for (const auto* prog : {&p.elevation, &p.azimuth})
          for (double tn : prog->time_s)
            if (tn > t0 && tn < t1 && prog->time_s.size() > 1) ev.push_back(tn);
      }
    }
    for (const auto& b : cfg_.burns) {
      const double end = b.start_s + b.duration_s;
      ev.push_back(b.start_s);
      ev.push_back(end);
      last_burnout_ = std::max(last_burnout_, thrust_end(b));
      const auto& st = cfg_.stages[b.stage];
      if (st.has_table())
        for (double tk : st.table.time_s)
          if (b.start_s + tk > b.start_s && b.start_s + tk < end) ev.push_back(b.start_s + tk);
    }
    for (const auto& s : cfg_.separations) ev.push_back(s.time_s);
    jettison_.clear();
    for (const auto& g : cfg_.element_groups) {
      ev.push_back(g.start_s);
      ev.push_back(g.end_s());
      last_burnout_ = std::max(last_burnout_, g.end_s());
      if (g.element.has_table())
        for (double tk : g.element.table.time_s)
          if (tk > 0 && tk < g.duration_s) ev.push_back(g.start_s + tk);
      jettison_.push_back(models::jettison_mass_kg(g));
    }
    if (cfg_.drag_enabled && cfg_.drag_start_s > 0) ev.push_back(cfg_.drag_start_s);
    if (std::isfinite(cfg_.end.end_time_s)) ev.push_back(cfg_.end.end_time_s);
    std::sort(ev.begin(), ev.end());
    events_.clear();
    for (double e : ev) {
      if (!(e > 0)) continue;
      if (!events_.empty() && e - events_.back() <= time_tolerance(e)) continue;
      if (e > cfg_.end.end_time_s + time_tolerance(e)) continue;
      events_.push_back(e);
    }
  }

  AscentConfig cfg_;
  models::Atmosphere atm_;
  models::DragCoefficient cd_;
  std::vector<double> events_;
  std::vector<bool> exhausted_;  // per burn: it ends because its stage's propellant is used up
  std::vector<double> jettison_;  // per element group: mass dropped at its burnout
  double last_burnout_ = 0;
  double rise_end_s_ = never;
  Vec3<double> pad_r_;
};

static_assert(HybridSystem<AscentSystem>);

}  // namespace trajopt::ode
