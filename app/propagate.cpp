// `trajopt propagate SCENARIO [--params parameters.csv]`: one propagation of the scenario's
// nominal guidance (or the given parameters) with the configured integrator; writes
// trajectory.csv, events.csv, final_state.csv, summary.csv, parameters.csv (and steps.csv with
// output.steps). SIGINT/SIGTERM ends the propagation where it is: the files are written up to
// there, status interrupted, exit 130.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <type_traits>

#include "commands.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/program_problem.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "optimise/problem.hpp"
#include "output/atomic_file.hpp"
#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "parameters_file.hpp"
#include "scenario/load.hpp"
#include "stop_signals.hpp"
#include "summary.hpp"

namespace trajopt::app {

// A parameter-mode ascent that stops with the insertion burn: did the ascent do what it is for?
// Not reaching the insertion (impact, end time first, target out of reach) or lacking the
// propellant for it makes the command fail (exit 1), files still written; whether the
// inserted orbit meets the target within tolerance is `feasible` / `constraint_violation`.
const char* ascent_status(const scenario::Scenario& sc, const mission::AscentEvaluation& ev) {
  if (sc.propagation.stop_at != scenario::StopAt::insertion || !ev.propagated) return nullptr;
  if (!ev.reached_insertion) return "no_insertion";
  // Short by more than the problem's tolerance on that constraint (kg): what `run` would call
  // infeasible. Within it, the burn still used all there was and the orbit shows the difference.
  if (ev.insertion_shortfall_kg > sc.optimiser.constraint_tolerance) return "insufficient_reserve";
  return nullptr;
}

// The propagated point assessed as `run` assesses its optimum (the ascent problem of a scenario
// with a target that stops with the insertion burn); nothing if it is not an optimisable problem
// (e.g. bounds that exclude the launch constraint).
struct AssessedPoint {
  optimise::Assessment assessment;
  std::vector<mission::ConstraintRecord> constraints;
};
std::optional<AssessedPoint> assess_point(const scenario::Scenario& sc, const std::vector<double>& values,
                                          const mission::AscentEvaluation& ev) {
  if (!sc.target || sc.propagation.stop_at != scenario::StopAt::insertion) return std::nullopt;
  try {
    const mission::AscentProblem problem(sc);
    const std::vector<double> x = problem.point(values, ev.insertion_reserve_kg);
    return AssessedPoint{optimise::assess(problem.evaluation_of(x.data(), ev), sc.optimiser.constraint_tolerance),
                         problem.constraint_records(x.data(), ev)};
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// Progress of a long propagation (anything longer than a second): the first line after
// one second, then at most one per second — simulated time reached, elapsed, ETA by the
// simulated-time rate so far. Empty with --quiet.
std::function<void(double)> progress_printer(const PropagateOptions& o, const std::string& name, double t_end,
                                             double wall0) {
  if (o.common.quiet) return {};
  return [name, t_end, wall0, next = 1.0](double t) mutable {
    const double elapsed = wall_seconds() - wall0;
    if (elapsed < next) return;
    next = elapsed + 1.0;
    const double fraction = std::isfinite(t_end) && t_end > 0 ? std::clamp(t / t_end, 0.0, 1.0) : 0.0;
    const std::string eta = fraction > 0 ? fmt::format(", ETA {:.3g} s", elapsed * (1 - fraction) / fraction) : "";
    fmt::print(stderr, "propagate {}: t = {:.6g} s of {:.6g} s ({:.1f} %) | {:.3g} s elapsed{}\n", name, t, t_end,
               100 * fraction, elapsed, eta);
  };
}

int run_propagate(const PropagateOptions& o) {
  scenario::Scenario sc;
  std::vector<ParameterValue> params;
  std::vector<double> values;
  double reserve = -1.0;  // < 0: the reserve that exactly covers the insertion burn
  try {
    sc = scenario::load_scenario(o.common.scenario, o.common.sets);
    if (!o.params_csv.empty()) params = read_parameters_file(o.params_csv);
    if (sc.kind == scenario::Kind::ascent && sc.parameter_mode()) {
      values = mission::nominal_parameters(sc);
      if (!params.empty()) apply_parameter_values(sc, params, o.params_csv, values, reserve);
    }
  } catch (const scenario::ScenarioError& e) {
    fmt::print(stderr, "trajopt propagate: {}\n", e.what());
    return exit_usage;
  } catch (const std::exception& e) {
    fmt::print(stderr, "trajopt propagate: {}\n", e.what());
    return exit_usage;
  }
  if (!output_dir_usable("propagate", output_dir(o.common, sc, "propagate"))) return exit_usage;
  const std::optional<mission::KernelWarmup> kernels = warm_up_kernels(sc, o.common, "propagate");  // before the clock
  if (!kernels) return exit_usage;
  const double wall0 = wall_seconds();
  StopSignals signals;
  mission::PropagationReport rep;
  output::KeyValueTable summary;
  begin_summary(summary, sc, "propagate");
  std::vector<output::ParameterRow> param_rows;
  const char* status = nullptr;  // a failed ascent (ascent_status), or nullptr
  std::optional<AssessedPoint> assessed;  // a parameter-mode ascent with a target
  try {
    if (sc.kind == scenario::Kind::ascent && sc.parameter_mode()) {
      const auto ev = mission::evaluate_ascent(sc, values, reserve, true, &stop_flag());
      rep = ev.propagation;
      status = ascent_status(sc, ev);
      if (status) summary.set("status", status);
      assessed = assess_point(sc, values, ev);
      if (assessed) add_objective_summary(summary, assessed->assessment);
      add_ascent_summary(summary, sc, ev);
      if (assessed) {
        add_violation_summary(summary, assessed->assessment, sc.optimiser.constraint_tolerance);
        add_constraint_summary(summary, assessed->constraints);
      }
      if (!ev.reached_insertion) add_orbit_summary(summary, sc.body, ev.propagation.final_x);  // where it ended
      param_rows = mission::parameter_rows(sc, values, ev.insertion_reserve_kg);
    } else if (sc.program_mode()) {
      // The design variables' values, assessed as `run` assesses its optimum.
      const mission::ProgramProblem problem(sc);
      const std::vector<double> x = problem.nominal_point();
      const auto ev = mission::evaluate_program(sc, x.data(), true, &stop_flag());
      if (!ev.configured) throw std::invalid_argument(ev.failure);  // inconsistent configuration: invalid input
      rep = ev.propagation;
      const auto records = problem.constraint_records(ev);
      const auto a = optimise::assess(problem.evaluation_of(ev), sc.optimiser.constraint_tolerance);
      assessed = AssessedPoint{a, records};
      add_objective_summary(summary, a, problem.objective_unit());
      add_program_summary(summary, sc, ev);
      add_violation_summary(summary, a, sc.optimiser.constraint_tolerance);
      add_constraint_summary(summary, records);
      param_rows = problem.parameter_rows(x.data());
    } else {
      mission::visit_system(sc, [&](const auto& sys, const auto& x0, double t_end) {
        rep = mission::run_propagation(sys, sc.integrator, 0.0, x0, t_end, sc.output.sample_step_s, true, sc.output.times_s,
                                       sc.output.steps, &stop_flag(), progress_printer(o, sc.name, t_end, wall0));
        if constexpr (std::is_same_v<std::decay_t<decltype(sys)>, ode::AscentSystem>)
          summary.set("GLOM_kg", sys.config().initial_mass_kg);
      });
      // The final orbit from the Cartesian columns of the final row: the raw state is not
      // Cartesian for every system (USM7 holds elements).
      const auto& f = rep.final_state;
      if (sc.kind != scenario::Kind::falling_body)
        add_orbit_summary(summary, sc.body, {f.x_m, f.y_m, f.z_m, f.vx_mps, f.vy_mps, f.vz_mps});
    }
  } catch (const std::invalid_argument& e) {
    // Inconsistencies only the model layer can see (e.g. overlapping phases): invalid input.
    fmt::print(stderr, "trajopt propagate: {}: {}\n", o.common.scenario, e.what());
    return exit_usage;
  }
  add_propagation_summary(summary, sc, rep, wall_seconds() - wall0);
  add_kernel_summary(summary, sc, *kernels);
  const bool interrupted = rep.status == integrators::PropagationStatus::interrupted;
  if (interrupted) summary.set("status", "interrupted");  // the files show how far it got
  const std::filesystem::path out = output_dir(o.common, sc, "propagate");
  if (const int written = write_result_set("propagate", out, result_files(rep, param_rows, summary, sc.output.steps), sc);
      written != exit_ok)
    return written;
  if (!o.common.quiet)
    fmt::print(stderr, "propagate {}: {} ({}){}, {} steps, {} events, cpu {:.3f} s → {}\n", sc.name,
               integrators::to_string(rep.status), rep.message, status ? fmt::format(", {}", status) : "",
               rep.counters.steps, rep.event_count, rep.cpu_s, out.string());
  if (!o.common.quiet && assessed && !assessed->assessment.feasible)
    if (const std::string unmet = unmet_constraints_report(assessed->constraints); !unmet.empty())
      fmt::print(stderr, "propagate {}: constraints not met:\n{}", sc.name, unmet);
  if (interrupted) return exit_interrupted;
  return rep.success() && !status ? exit_ok : exit_failed;
}

}  // namespace trajopt::app
