#include "summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/stepper_factory.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"

namespace trajopt::app {

double wall_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

output::FileSet result_files(const mission::PropagationReport& rep,
                             const std::vector<output::ParameterRow>& parameter_rows,
                             const output::KeyValueTable& summary, bool with_steps) {
  output::FileSet files{{"trajectory.csv", output::trajectory_table(rep.trajectory).text()},
                        {"events.csv", output::events_table(rep.events).text()},
                        {"final_state.csv", output::trajectory_table({rep.final_state}).text()},
                        {"parameters.csv", output::parameters_table(parameter_rows).text()}};
  if (with_steps) files.push_back({"steps.csv", output::steps_table(rep.steps).text()});
  files.push_back({"summary.csv", summary.text()});  // last, as always
  return files;
}

std::filesystem::path output_dir(const CommonOptions& o, const scenario::Scenario& s, const char* command) {
  if (!o.out_dir.empty()) return o.out_dir;
  const std::string run = "run";
  return std::filesystem::path("results") / (command == run ? s.name : s.name + "." + command);
}

bool output_dir_usable(const char* command, const std::filesystem::path& out) {
  const std::string why = output::unusable_result_folder(out);
  if (why.empty()) return true;
  fmt::print(stderr, "trajopt {}: --out {}\n", command, why);
  return false;
}

int write_result_set(const char* command, const std::filesystem::path& out, output::FileSet files,
                     const scenario::Scenario& s) {
  files.insert(files.begin(), {"scenario.yaml", scenario::to_yaml(s)});
  try {
    output::write_result_folder(out, files);
  } catch (const std::exception& e) {
    fmt::print(stderr, "trajopt {}: results not written: {}\n", command, e.what());
    return exit_write_failed;
  }
  return exit_ok;
}

namespace {
std::string& command_line() {
  static std::string line;
  return line;
}
}  // namespace

void record_command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const bool plain = !a.empty() && a.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;#~!") == std::string::npos;
    std::string quoted = "'";
    for (char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += (i ? " " : "") + (plain ? a : quoted + "'");
  }
  command_line() = line;
}

void begin_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const char* command) {
  kv.set("scenario", s.name).set("command", command).set("status", "ok");
  kv.set("trajopt_version", TRAJOPT_VERSION).set("trajopt_commit", build_commit());
  kv.set("command_line", command_line());
}

void add_orbit_summary(output::KeyValueTable& kv, const scenario::Body& body, const std::vector<double>& x) {
  if (x.size() < 6) return;
  const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
  const double energy = 0.5 * squared_norm(v) - body.mu_m3ps2 / norm(r);
  if (energy < 0) {
    const auto ap = elements::apsides_from_state(r, v, body.mu_m3ps2);
    kv.set("final_periapsis_altitude_m", ap.periapsis_m - body.radius_m);
    kv.set("final_apoapsis_altitude_m", ap.apoapsis_m - body.radius_m);
  } else {
    kv.set("final_periapsis_altitude_m", "unbound").set("final_apoapsis_altitude_m", "unbound");
  }
  kv.set("final_inclination_deg",
         elements::kepler_from_cartesian(r, v, body.mu_m3ps2).inclination_rad / constants::deg);
  kv.set("final_specific_energy_jpkg", energy);
}

void add_ascent_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::AscentEvaluation& ev) {
  kv.set("GLOM_kg", ev.glom_kg);
  double prop = ev.insertion_reserve_kg;
  for (std::size_t i = 0; i < ev.stage_propellant_kg.size(); ++i) {
    kv.set(fmt::format("stage{}_propellant_kg", i + 1), ev.stage_propellant_kg[i]);
    prop += ev.stage_propellant_kg[i];
  }
  kv.set("propellant_kg", prop);
  kv.set("insertion_reserve_kg", ev.insertion_reserve_kg);
  kv.set("insertion", !ev.reached_insertion ? "not reached" : ev.insertion_shortfall_kg > 0 ? "short of propellant" : "done");
  if (!ev.failure.empty()) kv.set("failure", ev.failure);
  if (ev.reached_insertion) {
    kv.set("insertion_delta_v_mps", ev.insertion_delta_v_mps);
    kv.set("insertion_propellant_kg", ev.insertion_propellant_kg);
    kv.set("insertion_shortfall_kg", ev.insertion_shortfall_kg);
    kv.set("coast_apoapsis_altitude_m", ev.coast_apoapsis_radius_m - s.body.radius_m);
    kv.set("final_periapsis_altitude_m", ev.final_periapsis_altitude_m);
    kv.set("final_apoapsis_altitude_m", ev.final_apoapsis_altitude_m);
    kv.set("final_inclination_deg", ev.final_inclination_deg);
  }
}

void add_objective_summary(output::KeyValueTable& kv, const optimise::Assessment& a) {
  add_objective_summary(kv, a, fmt::format("GLOM / {} kg", mission::AscentProblem::objective_scale_kg));
}

void add_objective_summary(output::KeyValueTable& kv, const optimise::Assessment& a, const std::string& unit) {
  kv.set("feasible", a.feasible ? "true" : "false");
  kv.set("objective", a.objective);
  kv.set("objective_unit", unit);
}

void add_program_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::ProgramEvaluation& ev) {
  kv.set("GLOM_kg", ev.glom_kg);
  if (ev.propagated) {
    kv.set("final_mass_kg", ev.final_mass_kg);
    kv.set("propellant_kg", ev.propellant_kg());  // burned (dropped inert masses not counted)
    kv.set("dropped_kg", ev.dropped_kg);
  }
  kv.set("cutoff_s", ev.end_time_s);
  if (!ev.failure.empty()) kv.set("failure", ev.failure);
  if (!ev.propagated) return;
  add_orbit_summary(kv, s.body, ev.propagation.final_x);
  const auto& e = ev.elements;
  kv.set("final_semi_major_axis_m", e.semi_major_axis_m);
  kv.set("final_eccentricity", e.eccentricity);
  kv.set("final_raan_deg", e.raan_rad / constants::deg);
  kv.set("final_arg_periapsis_deg", e.argument_of_periapsis_rad / constants::deg);
}

void add_violation_summary(output::KeyValueTable& kv, const optimise::Assessment& a, double constraint_tolerance) {
  kv.set("constraint_violation", a.violation);
  kv.set("constraint_tolerance", constraint_tolerance);
}

void add_constraint_summary(output::KeyValueTable& kv, const std::vector<mission::ConstraintRecord>& constraints) {
  for (const auto& c : constraints) {
    const std::string k = "constraint." + c.name + ".";
    if (c.known) kv.set(k + "value", c.value); else kv.set(k + "value", "unknown");
    kv.set(k + "relation", mission::to_string(c.relation)).set(k + "target", c.target);
    kv.set(k + "tolerance", c.tolerance).set(k + "unit", c.unit);
    if (c.known) kv.set(k + "violation", c.violation()); else kv.set(k + "violation", "unknown");
    kv.set(k + "status", !c.known ? "unknown" : c.satisfied() ? "ok" : "violated");
  }
}

std::string unmet_constraints_report(const std::vector<mission::ConstraintRecord>& constraints) {
  std::string out;
  for (const auto& c : constraints) {
    if (c.satisfied()) continue;
    const std::string need = fmt::format("needs {} {:.10g} {} within {:.3g} {}", mission::to_string(c.relation), c.target,
                                         c.unit, c.tolerance, c.unit);
    if (c.known)
      out += fmt::format("  {}: {:.10g} {}, {} (off by {:.4g} {})\n", c.name, c.value, c.unit, need, c.violation(), c.unit);
    else
      out += fmt::format("  {}: unknown (the ascent did not get there), {}\n", c.name, need);
  }
  return out;
}

void add_integrator_summary(output::KeyValueTable& kv, const scenario::Scenario& s) {
  const auto& in = s.integrator;
  kv.set("integrator", mission::method_name(in));
  if (in.method == scenario::Method::tsi) {
    kv.set("order", static_cast<long long>(mission::effective_tsi_order(in)));
    kv.set("order_setting", in.order > 0 ? std::to_string(in.order) : std::string("auto"));
    kv.set("tsi_step_rule", scenario::to_string(in.tsi_step_rule));
    kv.set("tsi_step_check", scenario::to_string(in.tsi_step_check));
    kv.set("tsi_compile", in.tsi_compile ? "true" : "false");
  } else {
    kv.set("order", "");
  }
  if (in.method == scenario::Method::rk4) {
    kv.set("tolerance", "").set("step_s", in.initial_step_s);
  } else {
    kv.set("tolerance", in.rtol).set("step_s", in.initial_step_s);
    kv.set("atol_position_m", in.atol_position_m).set("atol_velocity_mps", in.atol_velocity_mps);
    kv.set("atol_mass_kg", in.atol_mass_kg);
  }
}

void add_propagation_summary(output::KeyValueTable& kv, const scenario::Scenario& s,
                             const mission::PropagationReport& rep, double wall_s) {
  if (!rep.success())
    kv.set("status", integrators::is_numerical_failure(rep.status) ? "numerical_failure" : "propagation_failed");
  kv.set("propagation_status", integrators::to_string(rep.status));
  kv.set("message", rep.message);
  kv.set("final_time_s", rep.final_time_s);
  kv.set("propagations", 1);
  kv.set("threads", 1);
  kv.set("steps", static_cast<long long>(rep.counters.steps));
  kv.set("rejected_steps", static_cast<long long>(rep.counters.rejected_steps));
  kv.set("rhs_evaluations", static_cast<long long>(rep.counters.rhs_evaluations));
  kv.set("output_rhs_evaluations", static_cast<long long>(rep.counters.output_rhs_evaluations));
  kv.set("events", static_cast<long long>(rep.event_count));
  kv.set("cpu_s", rep.cpu_s);
  kv.set("wall_s", wall_s);
  add_integrator_summary(kv, s);
}

std::optional<mission::KernelWarmup> warm_up_kernels(const scenario::Scenario& s, const CommonOptions& o,
                                                     const char* command) {
  mission::KernelWarmup w;
  try {
    w = mission::warm_up_tsi_kernels(s);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "trajopt {}: {}: {}\n", command, o.scenario, e.what());
    return std::nullopt;
  }
  if (!o.quiet && w.compiled > 0)
    fmt::print(stderr, "{} {}: compiled {} TSI kernels in {:.3g} s, before the clock starts\n", command, s.name, w.compiled,
               w.compile_s);
  return w;
}

void add_kernel_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::KernelWarmup& warm) {
  if (s.integrator.method != scenario::Method::tsi || !s.integrator.tsi_compile) return;
  const mission::KernelWarmup now = mission::kernels_compiled_so_far();
  kv.set("tsi_kernels_compiled", static_cast<long long>(warm.compiled));
  kv.set("tsi_compile_s", warm.compile_s);
  kv.set("tsi_compile_in_clock_s", now.compile_s - warm.total_compile_s);
}

}  // namespace trajopt::app
