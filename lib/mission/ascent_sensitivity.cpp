#include "mission/ascent_sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <type_traits>

#include "core/constants.hpp"
#include "core/dual.hpp"
#include "core/vec3.hpp"
#include "integrators/rk/tableaus.hpp"
#include "scenario/load.hpp"

namespace trajopt::mission {
namespace {

using Sys = ode::AscentSystem;
using Node = integrators::Trace<Sys>::Node;

// The configuration values that depend on the parameters, flattened in a fixed layout:
//   [0] lift-off mass, [1] target semi-major axis, [2] target periapsis radius,
//   then per stage its inert mass, per phase (own thrust or 0, elevation, azimuth [rad], start),
//   per burn (start, end), per separation its time.
// `structure` names what the values mean; two configurations with the same structure have
// corresponding values.
struct ConfigValues {
  std::string structure;
  std::vector<double> v;
};

constexpr std::size_t first_stage = 3, per_phase = 4, per_burn = 2;

ConfigValues config_values(const Sys& sys, const AscentEvaluation& ev) {
  const auto& c = sys.config();
  ConfigValues out;
  out.v = {c.initial_mass_kg, c.insertion.target_semi_major_axis_m(c.body.reference_radius_m), ev.target_periapsis_radius_m};
  for (const auto& st : c.stages) out.v.push_back(st.inert_mass_kg);
  for (const auto& ph : c.phases) {
    out.structure += ph.name + (ph.thrust_n ? "(T);" : ";");
    out.v.push_back(ph.thrust_n.value_or(0.0));
    out.v.push_back(ph.elevation.angle_deg.front() * constants::deg);
    out.v.push_back(ph.azimuth.angle_deg.front() * constants::deg);
    out.v.push_back(ph.start_s);
  }
  for (const auto& b : c.burns) {
    out.structure += "burn " + std::to_string(b.stage) + ";";
    out.v.push_back(b.start_s);
    out.v.push_back(b.start_s + b.duration_s);
  }
  for (const auto& sep : c.separations) {
    out.structure += "separation " + std::to_string(sep.stage) + ";";
    out.v.push_back(sep.time_s);
  }
  return out;
}

// The configuration values at (params, reserve); false if the configuration is invalid there.
bool config_values_at(const scenario::Scenario& s, const std::vector<double>& params, double reserve, ConfigValues& out) {
  try {
    AscentEvaluation ev;
    const Sys sys = ascent_system(s, params, reserve, ev);
    out = config_values(sys, ev);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// d(config values)/d(variable k) for every variable: J[k][i]. The map is affine in each
// parameter alone (multi-linear: thrust × burn time in the propellant; ascent_sensitivity.hpp),
// so a one-sided difference is its derivative up to rounding; the step only has to keep the
// structure (backwards where a forward step would change it).
bool config_jacobian(const scenario::Scenario& s, const std::vector<double>& params, double reserve,
                     const std::vector<scenario::AscentParameter>& active, const ConfigValues& nominal,
                     std::vector<std::vector<double>>& J, std::string& why) {
  const std::size_t n = active.size() + 1;
  J.assign(n, std::vector<double>(nominal.v.size(), 0.0));
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<double> p = params;
    double r = reserve;
    double& xk = k < active.size() ? p[scenario::index(active[k])] : r;
    const double x0 = xk, h = 1e-4 * std::max(1.0, std::abs(x0));
    ConfigValues moved;
    bool ok = false;
    for (const double step : {h, -h}) {
      xk = x0 + step;
      if (config_values_at(s, p, r, moved) && moved.structure == nominal.structure) {
        const double dx = xk - x0;
        for (std::size_t i = 0; i < nominal.v.size(); ++i) J[k][i] = (moved.v[i] - nominal.v[i]) / dx;
        ok = true;
        break;
      }
    }
    if (!ok) {
      why = "the phase structure changes on both sides of variable " + std::to_string(k);
      return false;
    }
  }
  return true;
}

template <int P>
Dual<P> dual_of(const ConfigValues& c, const std::vector<std::vector<double>>& J, std::size_t i) {
  Dual<P> d(c.v[i]);
  for (std::size_t k = 0; k < J.size(); ++k) d.d[k] = J[k][i];
  return d;
}

// The ascent's physics with the configuration values as duals (the Model of integrators::replay).
template <int P>
class AscentReplay {
 public:
  using D = Dual<P>;
  AscentReplay(const Sys& sys, std::vector<ode::AscentPhaseValues<D>> phases, std::vector<D> event_times,
               std::vector<D> inert)
      : sys_(sys), phases_(std::move(phases)), event_times_(std::move(event_times)), inert_(std::move(inert)) {}

  template <class S>
  void rhs(const S& t, const S* x, S* dx, const ode::AscentMode& m) const {
    if constexpr (std::is_same_v<S, D>) sys_.rhs(t, x, dx, m, &phases_[static_cast<std::size_t>(m.phase)]);
    else sys_.rhs(t, x, dx, m);
  }
  template <class S>
  void switching(const S& t, const S* x, const ode::AscentMode& m, S* g) const {
    sys_.switching(t, x, m, g);
  }
  // The event the mode before it was waiting for (AscentMode::next_event).
  D time_event_time(const Node& e) const {
    const auto k = static_cast<std::size_t>(e.mode.next_event);
    return k < event_times_.size() ? event_times_[k] : D(e.t);
  }
  // Staging drops the stage's inert mass (ode/ascent.hpp on_time_event).
  void time_event_jump(const Node& e, D* x) const {
    const auto k = static_cast<std::size_t>(e.mode.next_event);
    if (k >= event_times_.size()) return;
    const double t = sys_.time_events()[k];
    for (const auto& sep : sys_.config().separations)
      if (std::abs(sep.time_s - t) <= Sys::time_tolerance(t)) x[6] -= inert_[static_cast<std::size_t>(sep.stage)];
  }
  // Section and Mach crossings leave the state as it is; the apoapsis ends the replay (the
  // insertion burn is evaluated from the state before it).
  void state_event_jump(const Node&, D*) const {}

 private:
  const Sys& sys_;
  std::vector<ode::AscentPhaseValues<D>> phases_;
  std::vector<D> event_times_, inert_;
};

// The config value index each time event comes from (phase start, burn start or end,
// separation), or npos for one that does not depend on the parameters (end time, drag start).
std::vector<std::size_t> event_sources(const Sys& sys, const ConfigValues& c) {
  const auto& cfg = sys.config();
  const std::size_t phase0 = first_stage + cfg.stages.size();
  const std::size_t burn0 = phase0 + per_phase * cfg.phases.size();
  const std::size_t sep0 = burn0 + per_burn * cfg.burns.size();
  std::vector<std::size_t> candidates;
  for (std::size_t i = 1; i < cfg.phases.size(); ++i) candidates.push_back(phase0 + per_phase * i + 3);
  for (std::size_t j = 0; j < cfg.burns.size(); ++j) {
    candidates.push_back(burn0 + per_burn * j);
    candidates.push_back(burn0 + per_burn * j + 1);
  }
  for (std::size_t q = 0; q < cfg.separations.size(); ++q) candidates.push_back(sep0 + q);
  std::vector<std::size_t> out;
  for (double te : sys.time_events()) {
    std::size_t src = std::string::npos;
    for (std::size_t i : candidates)
      if (std::abs(c.v[i] - te) <= Sys::time_tolerance(te)) {
        src = i;
        break;
      }
    out.push_back(src);
  }
  return out;
}

template <int P>
std::vector<double> derivatives(const Dual<P>& d, std::size_t n) {
  return std::vector<double>(d.d.begin(), d.d.begin() + static_cast<std::ptrdiff_t>(n));
}

bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max({1.0, std::abs(a), std::abs(b)}); }

template <class T, int P>
AscentSensitivities sensitivities_with(const scenario::Scenario& s, const std::vector<double>& params, double reserve,
                                       const std::vector<scenario::AscentParameter>& active, const AscentEvaluation& ev,
                                       const integrators::Trace<Sys>& trace) {
  using D = Dual<P>;
  AscentSensitivities out;
  const std::size_t n = active.size() + 1;
  AscentEvaluation ev0;
  const Sys sys = ascent_system(s, params, reserve, ev0);
  const ConfigValues c = config_values(sys, ev0);
  std::vector<std::vector<double>> J;
  if (!config_jacobian(s, params, reserve, active, c, J, out.reason)) return out;
  const auto& cfg = sys.config();

  std::vector<ode::AscentPhaseValues<D>> phases;
  const std::size_t phase0 = first_stage + cfg.stages.size();
  for (std::size_t i = 0; i < cfg.phases.size(); ++i) {
    const std::size_t b = phase0 + per_phase * i;
    phases.push_back({dual_of<P>(c, J, b), dual_of<P>(c, J, b + 1), dual_of<P>(c, J, b + 2)});
  }
  std::vector<D> event_times;
  const std::vector<std::size_t> sources = event_sources(sys, c);
  for (std::size_t k = 0; k < sources.size(); ++k)
    event_times.push_back(sources[k] == std::string::npos ? D(sys.time_events()[k]) : dual_of<P>(c, J, sources[k]));
  std::vector<D> inert;
  for (std::size_t i = 0; i < cfg.stages.size(); ++i) inert.push_back(dual_of<P>(c, J, first_stage + i));
  const AscentReplay<P> model(sys, std::move(phases), std::move(event_times), std::move(inert));

  integrators::DualState<P, Sys::N> x0{};
  const auto xi = sys.initial_state();
  for (int i = 0; i < Sys::N; ++i) x0[i] = D(xi[static_cast<std::size_t>(i)]);
  x0[6] = dual_of<P>(c, J, 0);
  const auto r = integrators::replay<T, P, Sys>(model, trace.nodes(), x0, D(0.0));
  if (!r.ok) {
    out.reason = r.message;
    return out;
  }
  if (!r.ended_on_event) {
    out.reason = "the propagation did not end with the insertion";
    return out;
  }

  // The insertion at the state just before it (ascent_evaluation.cpp insert_at_apoapsis with
  // ode/ascent.hpp insertion_at): ΔV = sqrt(μ(2/r − 1/a_t)) − |v| (elements::insertion_delta_v),
  // propellant m(1 − exp(−|ΔV|/(g0 Isp))) (models::propellant_for_delta_v); the burn is along v,
  // so the orbit's plane, and the inclination, are those of the state before it.
  const auto& x = r.before;
  const Vec3<D> rv{x[0], x[1], x[2]}, vv{x[3], x[4], x[5]};
  const D rn = norm(rv), vn = norm(vv);
  // r̂·v just before the burn: 0 at a located apoapsis up to the event location (its
  // derivative along the event surface is 0), the descent rate at a descending burnout.
  const D radial = dot(rv, vv) / rn;
  const D a_t = dual_of<P>(c, J, 1);
  const double mu = cfg.body.gravity.mu;
  const D dv = sqrt(mu * (2.0 / rn - 1.0 / a_t)) - vn;
  const double sign = dv.v >= 0.0 ? 1.0 : -1.0;
  const D prop = x[6] * (1.0 - exp(-(dv * sign) / (constants::g0 * sys.insertion_isp())));
  const Vec3<D> h = cross(rv, vv);
  const D incl = acos(h.z / norm(h)) / constants::deg;

  // The values must be the evaluation's own: anything else means the replay is not of this
  // evaluation (never a silent wrong derivative).
  constexpr double rel = 1e-9;
  if (!close(rn.v, ev.coast_apoapsis_radius_m, rel) || !close(radial.v, ev.insertion_radial_velocity_mps, rel) ||
      !close(prop.v, ev.insertion_propellant_kg, rel) || !close(incl.v, ev.final_inclination_deg, rel) ||
      !close(c.v[0], ev.glom_kg, rel)) {
    out.reason = "the replayed insertion differs from the evaluation";
    return out;
  }
  out.glom_kg = derivatives(dual_of<P>(c, J, 0), n);
  out.coast_apoapsis_radius_m = derivatives(rn, n);
  out.target_periapsis_radius_m = derivatives(dual_of<P>(c, J, 2), n);
  out.insertion_propellant_kg = derivatives(prop, n);
  out.inclination_deg = derivatives(incl, n);
  out.insertion_radial_velocity_mps = derivatives(radial, n);
  out.ok = true;
  return out;
}

template <int P>
AscentSensitivities sensitivities_for(const scenario::Scenario& s, const std::vector<double>& params, double reserve,
                                      const std::vector<scenario::AscentParameter>& active, const AscentEvaluation& ev,
                                      const integrators::Trace<Sys>& trace) {
  namespace rk = integrators::rk;
  switch (s.integrator.method) {
    case scenario::Method::rk4: return sensitivities_with<rk::RK4, P>(s, params, reserve, active, ev, trace);
    case scenario::Method::rkf45: return sensitivities_with<rk::RKF45, P>(s, params, reserve, active, ev, trace);
    case scenario::Method::rkf78: return sensitivities_with<rk::RKF78, P>(s, params, reserve, active, ev, trace);
    case scenario::Method::dopri87: return sensitivities_with<rk::DOPRI87, P>(s, params, reserve, active, ev, trace);
    default: break;
  }
  AscentSensitivities out;
  out.reason = sensitivities_unavailable(s);
  return out;
}

}  // namespace

std::string sensitivities_unavailable(const scenario::Scenario& s) {
  if (s.integrator.method == scenario::Method::tsi) return "integrator.method tsi has no sensitivity pass";
  if (s.kind != scenario::Kind::ascent || !s.parameter_mode()) return "only the parameterised ascent has exact derivatives";
  if (has_path_limits(s))
    return "target path limits (max_dynamic_pressure_pa, max_acceleration_mps2, min_altitude_m: extrema located on the "
           "solution have no sensitivity pass)";
  for (const auto& st : s.vehicle.stages) {
    if (!st.element_groups.empty()) return "element groups";
    if (!st.thrust_table.empty()) return "thrust tables";
  }
  return "";
}

AscentSensitivities ascent_sensitivities(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                         const std::vector<scenario::AscentParameter>& active, const AscentEvaluation& ev,
                                         const integrators::Trace<Sys>& trace) {
  AscentSensitivities out;
  out.reason = sensitivities_unavailable(s);
  if (!out.reason.empty()) return out;
  if (!ev.reached_insertion) {
    out.reason = ev.failure.empty() ? "no insertion" : ev.failure;
    return out;
  }
  try {
    const std::size_t n = active.size() + 1;
    if (n <= 8) return sensitivities_for<8>(s, params, reserve_kg, active, ev, trace);
    if (n <= 16) return sensitivities_for<16>(s, params, reserve_kg, active, ev, trace);
    out.reason = "more than 16 variables";
  } catch (const std::exception& e) {
    out.reason = std::string("sensitivities threw: ") + e.what();
  }
  return out;
}

}  // namespace trajopt::mission
