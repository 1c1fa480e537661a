#include "mission/ascent_from_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "models/propulsion.hpp"
#include "models/vehicle.hpp"
#include "scenario/atmosphere_model.hpp"
#include "scenario/element_model.hpp"

namespace trajopt::mission {
namespace {

models::AngleProgram angle_program(const scenario::AngleProgram& p, double fallback_deg) {
  if (!p.used()) return models::AngleProgram::constant(fallback_deg);
  if (p.is_constant()) return models::AngleProgram::constant(p.deg.front());
  return {p.t_s, p.deg};
}

// Element groups of every stage, timed from the stage's first ignition in c.burns: ignition_s
// after it, or at the burnout of an earlier group (after_group); each burns burn_time_s or until
// it runs dry.
void apply_element_groups(const scenario::Scenario& s, ode::AscentConfig& c) {
  for (std::size_t i = 0; i < s.vehicle.stages.size(); ++i) {
    const auto& st = s.vehicle.stages[i];
    if (st.element_groups.empty()) continue;
    double ignition = -1;
    for (const auto& b : c.burns)
      if (b.stage == static_cast<int>(i) && (ignition < 0 || b.start_s < ignition)) ignition = b.start_s;
    if (ignition < 0)
      throw std::invalid_argument("vehicle.stages." + std::to_string(i + 1) + ": has element_groups but never ignites");
    const std::size_t first = c.element_groups.size();
    for (const auto& g : st.element_groups) {
      models::ElementGroup m;
      m.name = g.name;
      m.count = g.count;
      m.element = scenario::element_model(g);
      m.propellant_kg = g.propellant_kg;
      m.start_s = g.after_group ? c.element_groups[first + static_cast<std::size_t>(*g.after_group - 1)].end_s()
                                : ignition + g.ignition_s;
      m.duration_s = g.burn_time_s ? *g.burn_time_s : models::time_to_dry_s(m.element, g.propellant_kg);
      c.element_groups.push_back(std::move(m));
    }
  }
}

models::SteeringLaw law_from(scenario::Steering s) {
  switch (s) {
    case scenario::Steering::vertical: return models::SteeringLaw::vertical;
    case scenario::Steering::angles: return models::SteeringLaw::angles;
    case scenario::Steering::along_ground_velocity: return models::SteeringLaw::along_ground_velocity;
    case scenario::Steering::gimbal: return models::SteeringLaw::gimbal;
    case scenario::Steering::linear_tangent: return models::SteeringLaw::linear_tangent;
  }
  return models::SteeringLaw::vertical;
}

}  // namespace

void apply_environment(const scenario::Scenario& s, ode::AscentConfig& c) {
  c.name = s.name;
  c.body.gravity.mu = s.body.mu_m3ps2;
  c.body.gravity.reference_radius_m = s.body.radius_m;
  c.body.gravity.use_j2 = s.body.j2 != 0.0;
  c.body.gravity.j2 = s.body.j2;
  c.body.reference_radius_m = s.body.radius_m;
  c.body.rotation_rate_radps = s.body.rotation_rate_radps;

  const auto& a = s.atmosphere;
  c.atmosphere = scenario::atmosphere_model(a, s.body);
  const auto& ae = s.aerodynamics;
  const bool any_area = ae.reference_area_m2 > 0.0 ||
                        std::any_of(s.vehicle.stages.begin(), s.vehicle.stages.end(),
                                    [](const auto& st) { return st.reference_area_m2.value_or(0.0) > 0.0; });
  c.drag_enabled = a.model != scenario::AtmosphereModel::none && ae.model != scenario::AerodynamicsModel::none && any_area;
  if (ae.model == scenario::AerodynamicsModel::constant) {
    c.aerodynamics.drag_coefficient = models::DragCoefficientTable::constant(ae.cd);
  } else if (ae.model == scenario::AerodynamicsModel::mach_table) {
    c.aerodynamics.drag_coefficient.mach.clear();
    c.aerodynamics.drag_coefficient.cd.clear();
    for (const auto& p : ae.cd_mach) {
      c.aerodynamics.drag_coefficient.mach.push_back(p.mach);
      c.aerodynamics.drag_coefficient.cd.push_back(p.cd);
    }
  }
  c.aerodynamics.reference_area_m2 = s.aerodynamics.reference_area_m2;
  c.launch.latitude_deg = s.launch.latitude_deg;
  c.launch.longitude_deg = s.launch.longitude_deg;
  c.launch.altitude_m = s.launch.altitude_m;
  for (const auto& st : s.vehicle.stages) c.stages.push_back(scenario::stage_model(st));
}

namespace {

void apply_end(const scenario::Scenario& s, ode::AscentConfig& c) {
  const auto& p = s.propagation;
  switch (p.stop_at) {
    case scenario::StopAt::time:
      c.end.end_time_s = p.end_time_s;
      break;
    case scenario::StopAt::apoapsis:
      c.end.end_time_s = p.max_time_s;
      c.end.stop_at_apoapsis = true;
      break;
    case scenario::StopAt::cutoff:  // the end of the last burn as flown now (design variables move it)
      c.end.end_time_s = c.burns.empty() ? p.end_time_s : c.burns.back().start_s + c.burns.back().duration_s;
      break;
    case scenario::StopAt::insertion:
      c.end.end_time_s = p.max_time_s;
      c.end.stop_at_apoapsis = true;
      c.insertion.enabled = true;
      c.insertion.dry_mass_kg = dry_mass_at_insertion(s);
      break;
  }
  if (s.target) {
    c.insertion.target_periapsis_altitude_m = s.target->periapsis_altitude_m;
    c.insertion.target_apoapsis_altitude_m = s.target->apoapsis_altitude_m;
  }
}

}  // namespace

namespace {

// Lift-off mass of explicit mode: vehicle.initial_mass_kg, else payload + Σ(inert + loaded
// propellant), a stage's loaded propellant being its propellant_kg or, without it, what its
// burns use. A stage with propellant_kg ends its burns when that is used up (ode/ascent.hpp); the
// burns of the other stages must fit in what initial_mass_kg leaves, or the mass would fall below
// the dry mass: that is invalid input.
double explicit_initial_mass_kg(const scenario::Scenario& s, ode::AscentConfig& c) {
  const auto& v = s.vehicle;
  const scenario::MassBudget mb = explicit_mass_budget(s, c);
  for (std::size_t i = 0; i < v.stages.size(); ++i) {
    c.stages[i].propellant_kg = v.stages[i].propellant_kg;
    c.stages[i].inert_mass_kg = mb.stage_inert_kg[i];
  }
  if (!v.initial_mass_kg) return mb.liftoff_kg();
  // The loader checks the scenario's own burns (scenario/load.cpp check_liftoff_budget); design
  // variables may move them past what initial_mass_kg leaves.
  const double m0 = *v.initial_mass_kg, free = m0 - mb.fixed_kg - mb.loaded_kg;
  auto kg = [](double m) { return fmt::format("{:.3f}", m); };
  if (free < -1e-9 * m0)
    throw std::invalid_argument("vehicle.initial_mass_kg " + kg(m0) + " kg is less than payload + inert masses + the stages' propellant_kg (" +
                                kg(mb.fixed_kg + mb.loaded_kg) + " kg)");
  if (mb.burns_need_kg > free + 1e-9 * m0)
    throw std::invalid_argument("vehicle.initial_mass_kg " + kg(m0) + " kg leaves " + kg(free) +
                                " kg of propellant, but the burns of the stages without propellant_kg use " + kg(mb.burns_need_kg) +
                                " kg: the mass would fall below the dry mass (give vehicle.stages.N.propellant_kg to end a "
                                "burn when its stage runs dry)");
  return m0;
}

}  // namespace

ode::AscentConfig ascent_config_explicit(const scenario::Scenario& s) {
  if (s.parameter_mode()) throw std::invalid_argument("scenario is in parameter mode");
  ode::AscentConfig c;
  apply_environment(s, c);
  for (const auto& b : s.burns) c.burns.push_back({b.stage - 1, b.start_s, b.duration_s, b.throttle});
  // Separation: explicit time, else the end of the stage's last burn; never the last stage.
  for (std::size_t i = 0; i + 1 < s.vehicle.stages.size(); ++i) {
    const auto& st = s.vehicle.stages[i];
    double t_sep = -1;
    if (st.separation_s) {
      t_sep = *st.separation_s;
    } else {
      for (const auto& b : s.burns)
        if (b.stage == static_cast<int>(i) + 1) t_sep = std::max(t_sep, b.start_s + b.duration_s);
    }
    if (t_sep >= 0) c.separations.push_back({static_cast<int>(i), t_sep});
  }
  double start = 0.0;
  for (const auto& ph : s.guidance.phases) {
    models::GuidancePhase g;
    g.name = ph.name;
    g.start_s = start;
    g.law = law_from(ph.steering);
    if (ph.steering == scenario::Steering::gimbal) {
      g.elevation = angle_program(ph.epsilon_deg, 0.0);
      g.azimuth = angle_program(ph.psi_deg, 0.0);
    } else {
      g.elevation = angle_program(ph.elevation_deg, 90.0);
      g.azimuth = angle_program(ph.azimuth_deg, 0.0);
    }
    g.tan_a = ph.tan_a;
    g.tan_b_per_s = ph.tan_b_per_s;
    c.phases.push_back(std::move(g));
    start = ph.until_s;
  }
  apply_element_groups(s, c);
  c.initial_mass_kg = explicit_initial_mass_kg(s, c);
  apply_end(s, c);
  if (c.insertion.enabled && !s.vehicle.stages.empty()) c.insertion.dry_mass_kg = s.vehicle.payload_kg + c.stages.back().inert_mass_kg;
  return c;
}

std::vector<double> nominal_parameters(const scenario::Scenario& s) {
  if (s.ascent_parameters.size() != scenario::ascent_parameter_count)
    throw std::invalid_argument("not a parameter-mode scenario (ascent_parameters)");
  std::vector<double> v;
  for (const auto& p : s.ascent_parameters) v.push_back(p.value);
  return v;
}

ode::AscentConfig ascent_config_from_parameters(const scenario::Scenario& s,
                                                const std::vector<double>& v,
                                                double initial_mass_kg) {
  if (v.size() != scenario::ascent_parameter_count) throw std::invalid_argument("ascent parameters: wrong count");
  if (s.vehicle.stages.size() != 2) throw std::invalid_argument("parameter mode needs exactly 2 stages");
  using P = scenario::AscentParameter;
  auto at = [&](P p) { return v[scenario::index(p)]; };
  const double t_v = at(P::t_v), t_T1 = at(P::t_T1), T_T1 = at(P::T_T1), eps_T1 = at(P::eps_T1),
               psi_T1 = at(P::psi_T1), t_1 = at(P::t_1), t_c1 = at(P::t_c1), t_2 = at(P::t_2),
               t_T2 = at(P::t_T2), eps_T2 = at(P::eps_T2), T_T2 = at(P::T_T2), a = at(P::a), e = at(P::e);
  ode::AscentConfig c;
  apply_environment(s, c);
  const double t2s = t_1 + t_c1;
  c.burns = {{0, 0.0, t_1}, {1, t2s, t_2}};
  c.separations = {{0, t_1}};
  auto add_phase = [&](const char* name, double start, models::SteeringLaw law, double el_deg,
                       double az_deg, std::optional<double> thrust) {
    if (!c.phases.empty() && !(start > c.phases.back().start_s)) c.phases.pop_back();  // zero length
    models::GuidancePhase g;
    g.name = name;
    g.start_s = start;
    g.law = law;
    g.elevation = models::AngleProgram::constant(el_deg);
    g.azimuth = models::AngleProgram::constant(az_deg);
    g.thrust_n = thrust;
    c.phases.push_back(std::move(g));
  };
  add_phase("vertical_rise", 0.0, models::SteeringLaw::vertical, 90.0, 0.0, std::nullopt);
  add_phase("control_1", t_v, models::SteeringLaw::angles, 90.0 - eps_T1, psi_T1, T_T1);
  add_phase("gravity_turn", t_v + t_T1, models::SteeringLaw::along_ground_velocity, 0.0, 0.0, std::nullopt);
  if (t_T2 < t_2) {
    add_phase("control_2", t2s + t_T2, models::SteeringLaw::gimbal, eps_T2, 0.0, T_T2);
    add_phase("coast", t2s + t_2, models::SteeringLaw::along_ground_velocity, 0.0, 0.0, std::nullopt);
  } else {
    add_phase("coast", t2s + t_2, models::SteeringLaw::along_ground_velocity, 0.0, 0.0, std::nullopt);
  }
  apply_element_groups(s, c);
  c.initial_mass_kg = initial_mass_kg;
  apply_end(s, c);
  // The target orbit of the insertion burn is the parameters' (a, e).
  c.insertion.target_periapsis_altitude_m = a * (1.0 - e) - s.body.radius_m;
  c.insertion.target_apoapsis_altitude_m = a * (1.0 + e) - s.body.radius_m;
  return c;
}

scenario::MassBudget explicit_mass_budget(const scenario::Scenario& s, const ode::AscentConfig& c) {
  return scenario::mass_budget(s.vehicle, propellant_burned_kg(c));
}

double element_groups_mass_kg(const scenario::Vehicle& v) {
  double m = 0;
  for (const auto& st : v.stages)
    for (const auto& g : st.element_groups) m += g.count * (g.inert_kg + g.propellant_kg);
  return m;
}

double dry_mass_at_insertion(const scenario::Scenario& s) {
  return s.vehicle.stages.empty() ? 0.0 : s.vehicle.payload_kg + s.vehicle.stages.back().inert_kg;
}

}  // namespace trajopt::mission
