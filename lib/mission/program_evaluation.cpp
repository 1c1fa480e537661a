#include "mission/program_evaluation.hpp"

#include <cmath>
#include <exception>

#include <fmt/format.h>

#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/systems.hpp"
#include "models/vehicle.hpp"
#include "ode/ascent.hpp"

namespace trajopt::mission {

scenario::Scenario program_scenario(const scenario::Scenario& s, const double* x) {
  scenario::Scenario c = s;
  scenario::apply_design(c, *s.design, x);
  return c;
}

ProgramEvaluation evaluate_program(const scenario::Scenario& s, const double* x, bool record,
                                   const std::atomic<bool>* stop) {
  ProgramEvaluation ev;
  try {
    const scenario::Scenario c = program_scenario(s, x);
    const ode::AscentSystem sys(ascent_config_explicit(c));
    ev.configured = true;
    ev.glom_kg = sys.config().initial_mass_kg;
    ev.end_time_s = sys.config().end.end_time_s;
    for (const auto& sep : sys.config().separations)
      if (sep.time_s <= ev.end_time_s) ev.dropped_kg += sys.config().stages[static_cast<std::size_t>(sep.stage)].inert_mass_kg;
    for (const auto& g : sys.config().element_groups)
      if (g.end_s() <= ev.end_time_s) ev.dropped_kg += models::jettison_mass_kg(g);
    ev.payload_kg = ev.glom_kg - explicit_mass_budget(c, sys.config()).liftoff_kg() + c.vehicle.payload_kg;
    ev.outcome.track_path = record || has_path_limits(c);
    ev.propagation = run_propagation(sys, c.integrator, 0.0, to_state<ode::AscentSystem::N>(sys.initial_state()),
                                     ev.end_time_s, c.output.sample_step_s, record, c.output.times_s,
                                     record && c.output.steps, stop, {}, record,
                                     static_cast<integrators::Trace<ode::AscentSystem>*>(nullptr), &ev.outcome);
    ev.path = ev.outcome.path_values();
  } catch (const std::exception& e) {  // the configuration at x is inconsistent (std::invalid_argument)
    ev.failure = std::string("inconsistent at this point: ") + e.what();
    return ev;
  }
  const auto& rep = ev.propagation;
  if (!rep.success()) {
    ev.failure = fmt::format("propagation {}: {}", integrators::to_string(rep.status), rep.message);
    return ev;
  }
  if (rep.final_x.size() != 7) {
    ev.failure = "no final state";
    return ev;
  }
  ev.final_mass_kg = rep.final_x[6];
  // Ended before its end time: an impact (the only other terminal event of an explicit ascent
  // without an apoapsis stop).
  if (rep.final_time_s < ev.end_time_s - 1e-9 * std::max(1.0, ev.end_time_s)) {
    ev.failure = fmt::format("ended at {:.6g} s before the end {:.6g} s ({})", rep.final_time_s, ev.end_time_s,
                             rep.events.empty() ? std::string("?") : rep.events.back().event);
    return ev;
  }
  ev.propagated = true;
  const Vec3<double> r{rep.final_x[0], rep.final_x[1], rep.final_x[2]}, v{rep.final_x[3], rep.final_x[4], rep.final_x[5]};
  const double mu = s.body.mu_m3ps2;
  ev.bound = 0.5 * squared_norm(v) - mu / norm(r) < 0.0;
  ev.elements = elements::kepler_from_cartesian(r, v, mu);
  if (!ev.bound) ev.failure = "the final orbit is not bound (no ellipse to compare with the target elements)";
  return ev;
}

}  // namespace trajopt::mission
