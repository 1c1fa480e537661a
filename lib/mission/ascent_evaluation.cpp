#include "mission/ascent_evaluation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_sensitivity.hpp"
#include "mission/systems.hpp"
#include "models/propulsion.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt::mission {
namespace {

// The insertion burn at the apoapsis state xa into ev. Where the target orbit cannot be reached
// (r ≥ 2·a_target: vis-viva has no speed there) ev.unreachable is set and the burn is continued
// for the optimiser by |ΔV| = |v| + sqrt(μ (1/a_target − 2/r)): at the boundary r = 2·a_target
// this is the reachable side's limit (stopping the vehicle, ΔV = −|v|), and it grows beyond it,
// so the insertion constraint stays continuous and tells the solver which way to go.
void insert_at_apoapsis(const ode::AscentSystem& sys, const double* xa, AscentEvaluation& ev) {
  const auto ins = sys.insertion_at(xa);
  if (ins.feasible) {
    ev.insertion_delta_v_mps = ins.delta_v_mps;
    ev.insertion_propellant_kg = ins.propellant_kg;
    ev.insertion_shortfall_kg = ins.shortfall_kg;
    return;
  }
  const auto& cfg = sys.config();
  const double mu = cfg.body.gravity.mu;
  const double a_t = cfg.insertion.target_semi_major_axis_m(cfg.body.reference_radius_m);
  const double r = std::sqrt(xa[0] * xa[0] + xa[1] * xa[1] + xa[2] * xa[2]);
  const double v = std::sqrt(xa[3] * xa[3] + xa[4] * xa[4] + xa[5] * xa[5]);
  ev.unreachable = true;
  ev.insertion_delta_v_mps = v + std::sqrt(std::max(0.0, mu * (1.0 / a_t - 2.0 / r)));
  ev.insertion_propellant_kg = models::propellant_for_delta_v(xa[6], ev.insertion_delta_v_mps, sys.insertion_isp());
}

// The propagation stopped at its end time on the final coast, still climbing: predict the
// apoapsis and the insertion burn there from the two-body orbit of the final state (the
// tangential burn keeps the orbit's plane, so the inclination is the final state's). Nothing is
// predicted for an unbound orbit (no apoapsis) or a descending state (the apoapsis event would
// have ended the propagation).
void predict_apoapsis(const ode::AscentSystem& sys, const std::vector<double>& x, AscentEvaluation& ev) {
  if (x.size() != 7) return;
  const double mu = sys.config().body.gravity.mu;
  const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
  if (!(0.5 * squared_norm(v) - mu / norm(r) < 0.0) || !(dot(r, v) > 0.0)) return;
  const double ra = elements::apsides_from_state(r, v, mu).apoapsis_m;
  const double va = norm(cross(r, v)) / ra;  // angular momentum at the apoapsis, where r ⟂ v
  const std::array<double, 7> xa{ra, 0.0, 0.0, 0.0, va, 0.0, x[6]};
  ev.predicted = true;
  ev.coast_apoapsis_radius_m = ra;
  ev.insertion_radial_velocity_mps = 0.0;
  ev.final_inclination_deg = elements::kepler_from_cartesian(r, v, mu).inclination_rad / constants::deg;
  insert_at_apoapsis(sys, xa.data(), ev);
  ev.failure += ev.unreachable ? "; apoapsis predicted beyond the end time, target orbit unreachable from it"
                               : "; apoapsis predicted beyond the end time";
}

}  // namespace

ode::AscentSystem ascent_system(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                AscentEvaluation& ev) {
  ev.insertion_reserve_kg = reserve_kg;
  // Lift-off mass from the loaded propellant: burned per stage + the insertion reserve.
  ode::AscentConfig cfg = ascent_config_from_parameters(s, params, 0.0);
  ev.stage_propellant_kg = propellant_burned_kg(cfg);
  double m0 = s.vehicle.payload_kg + reserve_kg + element_groups_mass_kg(s.vehicle);
  const std::size_t last = s.vehicle.stages.size() - 1;
  for (std::size_t i = 0; i < s.vehicle.stages.size(); ++i) {
    const double loaded = ev.stage_propellant_kg[i] + (i == last ? reserve_kg : 0.0);
    cfg.stages[i].inert_mass_kg = s.vehicle.stages[i].inert_with(loaded);  // a + b·propellant
    m0 += cfg.stages[i].inert_mass_kg + ev.stage_propellant_kg[i];
  }
  if (cfg.insertion.enabled) cfg.insertion.dry_mass_kg = s.vehicle.payload_kg + cfg.stages[last].inert_mass_kg;
  cfg.initial_mass_kg = m0;
  ev.glom_kg = m0;
  ev.target_periapsis_radius_m = s.body.radius_m + cfg.insertion.target_periapsis_altitude_m;
  return ode::AscentSystem(std::move(cfg));
}

namespace {

AscentEvaluation evaluate_once(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                               bool record, const std::atomic<bool>* stop,
                               integrators::Trace<ode::AscentSystem>* trace = nullptr) {
  AscentEvaluation ev;
  const ode::AscentSystem sys = ascent_system(s, params, reserve_kg, ev);
  ev.outcome.track_path = record || has_path_limits(s);
  ev.propagation = run_propagation(sys, s.integrator, 0.0, to_state<ode::AscentSystem::N>(sys.initial_state()),
                                   sys.config().end.end_time_s, s.output.sample_step_s, record, s.output.times_s,
                                   record && s.output.steps, stop, {}, record, trace, &ev.outcome);
  const auto& rep = ev.propagation;
  ev.path = ev.outcome.path_values();
  ev.propagated = rep.success();
  if (!ev.propagated) {
    ev.failure = std::string("propagation ") + std::string(integrators::to_string(rep.status)) + ": " + rep.message;
    return ev;
  }
  const bool inserted = ev.outcome.at_insertion() && ev.outcome.has_pre_burn;
  if (!inserted) {
    ev.failure = rep.events.empty() ? "no insertion" : "ended with " + rep.events.back().event;
    if (rep.final_time_s >= sys.config().end.end_time_s && rep.final_time_s >= sys.last_burnout_s())
      predict_apoapsis(sys, rep.final_x, ev);
    return ev;
  }
  const double* xp = ev.outcome.pre_burn_x.data();
  const Vec3<double> rp{xp[0], xp[1], xp[2]}, vp{xp[3], xp[4], xp[5]};
  ev.coast_apoapsis_radius_m = norm(rp);
  ev.insertion_radial_velocity_mps = dot(rp, vp) / norm(rp);
  insert_at_apoapsis(sys, xp, ev);
  if (ev.unreachable) {
    ev.final_inclination_deg = elements::kepler_from_cartesian(rp, vp, s.body.mu_m3ps2).inclination_rad / constants::deg;
    ev.failure = "target orbit unreachable from the coast apoapsis";
    return ev;
  }
  ev.reached_insertion = true;
  const Vec3<double> r{rep.final_x[0], rep.final_x[1], rep.final_x[2]};
  const Vec3<double> v{rep.final_x[3], rep.final_x[4], rep.final_x[5]};
  const auto ap = elements::apsides_from_state(r, v, s.body.mu_m3ps2);
  ev.final_periapsis_altitude_m = ap.periapsis_m - s.body.radius_m;
  ev.final_apoapsis_altitude_m = ap.apoapsis_m - s.body.radius_m;
  ev.final_inclination_deg = elements::kepler_from_cartesian(r, v, s.body.mu_m3ps2).inclination_rad / constants::deg;
  return ev;
}

}  // namespace

AscentEvaluation evaluate_ascent_traced(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                        bool record_trajectory, integrators::Trace<ode::AscentSystem>& trace) {
  trace.clear();
  return evaluate_once(s, params, reserve_kg, record_trajectory, nullptr, &trace);
}

bool has_path_limits(const scenario::Scenario& s) {
  const auto& t = s.target;
  return t && (t->max_dynamic_pressure_pa || t->max_acceleration_mps2 || t->min_altitude_m);
}

AscentEvaluation evaluate_ascent(const scenario::Scenario& s, const std::vector<double>& params,
                                 double reserve_kg, bool record, const std::atomic<bool>* stop) {
  if (reserve_kg >= 0) return evaluate_once(s, params, reserve_kg, record, stop);
  // Self-consistent reserve: the burn needs m_apo(1 − E) with m_apo = m_dry + reserve, so the
  // reserve r solves g(r) = m_dry (1 − E(r))/E(r) − r = 0, where E = exp(−|ΔV|/(g0 Isp)) and ΔV
  // depends on r through the whole ascent (a heavier vehicle coasts to a lower apoapsis). The
  // plain fixed point r ← r + g(r) contracts only by ≈ 0.6 per step on the baseline (8 steps left
  // it 7 g short); secant steps on g converge in a few propagations.
  const double m_dry = dry_mass_at_insertion(s);
  const auto& last = s.vehicle.stages.back();
  const double isp = last.thrust_table.empty() ? last.isp_s : last.thrust_table.back().isp_s;
  AscentEvaluation ev;
  auto residual = [&](double r, double& g) {
    ev = evaluate_once(s, params, r, false, stop);
    if (!ev.reached_insertion) return false;
    const double E = std::exp(-std::abs(ev.insertion_delta_v_mps) / (constants::g0 * isp));
    g = m_dry * (1.0 - E) / E - r;
    return std::isfinite(g);
  };
  double r_prev = 0.0, g_prev = 0.0;
  if (!residual(r_prev, g_prev)) return evaluate_once(s, params, 0.0, record, stop);
  double r = r_prev + g_prev, g = 0.0;  // first step: fixed point
  for (int it = 0; it < 30; ++it) {
    if (!residual(r, g)) {  // the ascent stopped inserting: keep the last reserve that did
      r = r_prev;
      break;
    }
    if (std::abs(g) < 1e-12 * std::max(1.0, r)) break;
    const double slope = (g - g_prev) / (r - r_prev);
    double r_next = slope < 0.0 && std::isfinite(slope) ? r - g / slope : r + g;  // secant, or fixed point
    r_next = std::max(0.0, r_next);
    r_prev = r;
    g_prev = g;
    r = r_next;
  }
  return evaluate_once(s, params, r, record, stop);
}

std::vector<output::ParameterRow> parameter_rows(const scenario::Scenario& s,
                                                 const std::vector<double>& params,
                                                 double reserve_kg) {
  std::vector<output::ParameterRow> rows;
  for (const auto& d : scenario::ascent_parameter_table) {
    const double v = params[scenario::index(d.id)];
    const auto* p = s.parameter(d.id);
    rows.push_back({std::string(d.name), v, p ? p->lower : v, p ? p->upper : v, std::string(d.unit), p && p->active});
  }
  rows.push_back({reserve_parameter_name, reserve_kg, 0.0, scenario::unbounded, "kg", true});
  return rows;
}

}  // namespace trajopt::mission
