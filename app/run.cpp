// `trajopt run SCENARIO [--out DIR] [--set K=V]... [--seed N] [--threads N] [--quiet] [--check-gradients]`: the
// lowest-GLOM ascent of docs/formulation.md by monotonic basin hopping (lib/optimise/mbh) around NLopt
// SLSQP (default) or Ipopt (optimiser.local: ipopt) on mission::AscentProblem, or, for a scenario
// with a design section, the program-mode problem mission::ProgramProblem (formulation.md §7).
//
// Reproducibility: the result depends on the scenario, optimiser.seed (or --seed) and
// optimiser.chains — never on --threads: each chain has its own seed and budget share, and the
// chains are merged in index order (mbh.hpp). Only the wall-time budget (optimiser.max_wall_s)
// and an interruption can make a run timing-dependent.
//
// Writes every result file of `run` (summary, parameters, trajectory, events, final_state,
// mbh_log), the best solution re-propagated with its trajectory rows. Exit codes: 0 feasible
// optimum; 1 no feasible solution (status infeasible, files still written); 2 invalid input
// (nothing written); 130 SIGINT/SIGTERM (the best so far is written, status interrupted).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "mission/ascent_optimisation.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/program_optimisation.hpp"
#include "mission/program_problem.hpp"
#include "mission/ascent_sensitivity.hpp"
#include "optimise/gradients.hpp"
#include "optimise/mbh.hpp"
#include "output/atomic_file.hpp"
#include "output/result_tables.hpp"
#include "refine.hpp"
#include "scenario/load.hpp"
#include "stop_signals.hpp"
#include "summary.hpp"

namespace trajopt::app {
namespace {

// Per-chain bests in summary.csv (objective and GLOM), and how far apart they are.
void add_chain_spread_summary(output::KeyValueTable& kv, const optimise::ChainSpread& s, const optimise::ObjectiveDisplay& d) {
  const double kg = d.scale;
  kv.set("chains_feasible", static_cast<long long>(s.feasible_chains));
  if (s.feasible_chains == 0) return;
  kv.set("chain_best_objective", s.best_objective).set("chain_best_" + d.name + "_kg", kg * s.best_objective);
  kv.set("chain_worst", static_cast<long long>(s.worst_chain));
  kv.set("chain_worst_objective", s.worst_objective).set("chain_worst_" + d.name + "_kg", kg * s.worst_objective);
  kv.set("chain_spread_relative", s.relative).set("chain_spread_threshold", optimise::chain_spread_threshold);
}

std::string chain_spread_warning(const std::string& name, const optimise::ChainSpread& s, const optimise::ObjectiveDisplay& d) {
  const double kg = d.scale;
  std::string what;
  if (s.feasible_chains < s.chains)
    what = fmt::format("{} of {} chains found no feasible point", s.chains - s.feasible_chains, s.chains);
  if (s.relative > optimise::chain_spread_threshold)
    what += fmt::format("{}best {} {:.4f} kg (chain {}), worst {:.4f} kg (chain {}): {:.3g} % apart (threshold {:g} %)",
                        what.empty() ? "" : "; ", d.name, kg * s.best_objective, s.best_chain, kg * s.worst_objective,
                        s.worst_chain, 100 * s.relative, 100 * optimise::chain_spread_threshold);
  return fmt::format("trajopt run: warning: {}: the chains disagree: {}; a larger budget (optimiser.hops, "
                     "optimiser.chains) may find a better optimum\n",
                     name, what);
}

// What both problems (parameter mode: AscentProblem; program mode: ProgramProblem) hand to the
// result files after their search.
struct RunOutcome {
  const optimise::MbhResult* mbh = nullptr;
  std::string local_solver;
  const mission::PropagationReport* best = nullptr;
  const optimise::Evaluation* best_evaluation = nullptr;
  optimise::Assessment assessment;
  const std::vector<mission::ConstraintRecord>* constraints = nullptr;
  const std::vector<output::ParameterRow>* parameters = nullptr;
  optimise::ObjectiveDisplay shown;  // the objective in kg (progress, chain spread, last line)
  std::string objective_unit;        // summary.csv objective_unit
  double objective_kg = 0;           // the best point's (GLOM, final mass, ...)
  std::function<void(output::KeyValueTable&)> add_problem_summary;  // after the objective
  RefineOutcome refinement;  // optimiser.refine: collocation (program mode)
};

int write_run(const RunOptions& o, const scenario::Scenario& sc, const mission::KernelWarmup& kernels,
              const StopSignals& signals, const RunOutcome& r, double wall0, double cpu0) {
  const auto& opt = sc.optimiser;
  const optimise::MbhResult& res = *r.mbh;
  const bool interrupted = res.status == optimise::MbhStatus::interrupted || signals.requested();
  const optimise::Assessment& a = r.assessment;
  const double wall_s = wall_seconds() - wall0, cpu_s = mission::process_cpu_seconds() - cpu0;

  output::KeyValueTable summary;
  begin_summary(summary, sc, "run");
  summary.set("status", interrupted ? "interrupted" : a.feasible ? "ok" : "infeasible");
  add_objective_summary(summary, a, r.objective_unit);
  r.add_problem_summary(summary);
  add_violation_summary(summary, a, opt.constraint_tolerance);
  add_constraint_summary(summary, *r.constraints);
  if (!r.best_evaluation->ok) summary.set("evaluation_failure", r.best_evaluation->reason);
  summary.set("mbh_status", optimise::to_string(res.status));
  summary.set("local_solver", r.local_solver);
  summary.set("hops", static_cast<long long>(res.hops));
  summary.set("funnels", static_cast<long long>(res.funnels));
  summary.set("local_solves", static_cast<long long>(res.log.size()));
  long long feasible_solves = 0, evaluation_capped = 0, iteration_capped = 0;
  for (const auto& row : res.log) {
    feasible_solves += row.feasible;
    evaluation_capped += row.local_status == optimise::LocalStatus::evaluation_limit;
    iteration_capped += row.local_status == optimise::LocalStatus::iteration_limit;
  }
  summary.set("local_solves_feasible", feasible_solves);
  summary.set("local_solves_at_evaluation_limit", evaluation_capped);
  summary.set("local_solves_at_iteration_limit", iteration_capped);
  // Every problem evaluation (finite differences included) is one full propagation.
  summary.set("propagations", static_cast<long long>(res.evaluations));
  summary.set("propagations_per_s", res.wall_s > 0 ? static_cast<double>(res.evaluations) / res.wall_s : 0.0);
  summary.set("cpu_s", cpu_s);
  summary.set("wall_s", wall_s);
  summary.set("mbh_wall_s", res.wall_s);
  add_integrator_summary(summary, sc);
  add_kernel_summary(summary, sc, kernels);
  summary.set("seed", std::to_string(opt.seed));
  summary.set("chains", static_cast<long long>(opt.chains));
  summary.set("threads", static_cast<long long>(res.threads));  // used
  summary.set("threads_requested", static_cast<long long>(o.common.threads));  // --threads (0: all cores)
  summary.set("best_chain", static_cast<long long>(res.best_chain));
  const optimise::ChainSpread spread = optimise::chain_spread(res);
  add_chain_spread_summary(summary, spread, r.shown);
  if (r.refinement.add_summary) r.refinement.add_summary(summary);

  output::FileSet files = result_files(*r.best, *r.parameters, summary, sc.output.steps);
  files.insert(files.end() - 1, {"mbh_log.csv", output::mbh_log_table(res.log).text()});  // before summary.csv
  files.insert(files.end() - 1, r.refinement.files.begin(), r.refinement.files.end());
  const std::filesystem::path out = output_dir(o.common, sc, "run");
  if (const int written = write_result_set("run", out, files, sc); written != exit_ok) return written;
  if (!o.common.quiet) {
    fmt::print(stderr, "{}\n", res.brief_report());
    fmt::print(stderr, "run {}: {} {} {:.4f} kg, {} propagations ({:.0f}/s), wall {:.2f} s → {}\n", sc.name,
               interrupted ? "interrupted" : a.feasible ? "feasible" : "infeasible", r.shown.name, r.objective_kg,
               res.evaluations, res.wall_s > 0 ? static_cast<double>(res.evaluations) / res.wall_s : 0.0, wall_s,
               out.string());
    if (const std::string unmet = unmet_constraints_report(*r.constraints); !a.feasible && !unmet.empty())
      fmt::print(stderr, "run {}: constraints not met:\n{}", sc.name, unmet);
  }
  if (spread.disagree(optimise::chain_spread_threshold))
    fmt::print(stderr, "{}", chain_spread_warning(sc.name, spread, r.shown));
  if (interrupted) return exit_interrupted;
  return a.feasible ? exit_ok : exit_failed;
}

// --check-gradients: exact derivatives against central differences at the start point (the
// nominal parameters and the reserve that covers their insertion), per variable the largest
// relative difference over the objective and the constraints (entries below 1e-6, or below 1e-3
// of their row's largest, are compared at that scale: r̂·v at the apoapsis has derivative 0 and
// differences that are noise). Exit 0 when the check was made, 1 when it could not be.
int check_gradients(scenario::Scenario sc) {
  sc.optimiser.gradient = scenario::Gradient::exact;
  const std::string why = mission::sensitivities_unavailable(sc);
  if (!why.empty()) {
    fmt::print(stderr, "trajopt run: --check-gradients: no exact derivatives for this scenario: {}\n", why);
    return 1;
  }
  const mission::AscentProblem p(sc);
  const std::vector<double> x = p.nominal_point();
  const optimise::GradientCheck c = optimise::check_gradient(p, x.data(), optimise::FdScheme::central, 1e-6, 1e-3);
  if (!c.available) {
    fmt::print(stderr, "trajopt run: --check-gradients: no exact derivatives at the start point: {}\n",
               p.evaluate(x.data()).reason);
    return 1;
  }
  const auto names = p.variable_names();
  const auto rows = p.constraint_names();
  fmt::print("exact derivatives vs central differences at the start point ({}, integrator {} rtol {:g})\n", sc.name,
             scenario::to_string(sc.integrator.method), sc.integrator.rtol);
  fmt::print("{:<22} {:>16} {:>18}  {}\n", "variable", "value", "max_rel_difference", "row");
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::size_t r = c.variable_worst_row[j];
    fmt::print("{:<22} {:>16.10g} {:>18.3g}  {}\n", names[j], x[j], c.variable_rel_error[j],
               r == 0 ? std::string("objective") : rows[r - 1]);
  }
  fmt::print("max {:.3g} ({} evaluations)\n", c.max_rel_error, c.evaluations);
  return 0;
}

}  // namespace

int run_optimise(const RunOptions& o) {
  scenario::Scenario sc;
  std::optional<optimise::ObjectiveDisplay> shown;
  try {
    std::vector<std::string> sets = o.common.sets;
    if (!o.seed.empty()) sets.push_back("optimiser.seed=" + o.seed);  // --seed wins over --set
    sc = scenario::load_scenario(o.common.scenario, sets);
    // A scenario that is not an optimisable ascent: usage error.
    if (sc.program_mode()) {
      const mission::ProgramProblem check(sc);
      shown = optimise::ObjectiveDisplay{check.objective_label(), check.objective_kg(1.0), "kg"};
    } else {
      const mission::AscentProblem check(sc);
      shown = optimise::ObjectiveDisplay{"GLOM", mission::AscentProblem::objective_scale_kg, "kg"};
    }
  } catch (const std::invalid_argument& e) {  // a valid scenario that is not an optimisation problem
    fmt::print(stderr, "trajopt run: {}: {}\n", o.common.scenario, e.what());
    return exit_usage;
  } catch (const std::exception& e) {  // ScenarioError (file:line: key message)
    std::string msg = e.what();
    const std::string as_set = "--set optimiser.seed=" + o.seed + ":";
    if (!o.seed.empty() && msg.rfind(as_set, 0) == 0) msg = "--seed " + o.seed + ":" + msg.substr(as_set.size());
    fmt::print(stderr, "trajopt run: {}\n", msg);
    return exit_usage;
  }
  if (o.check_gradients)
    return sc.optimiser.refine == scenario::Refine::collocation ? check_collocation_derivatives(sc) : check_gradients(sc);
  if (!output_dir_usable("run", output_dir(o.common, sc, "run"))) return exit_usage;
  const std::optional<mission::KernelWarmup> kernels = warm_up_kernels(sc, o.common, "run");  // before the clock
  if (!kernels) return exit_usage;
  const double wall0 = wall_seconds(), cpu0 = mission::process_cpu_seconds();

  StopSignals signals;
  mission::OptimisationControl control;
  control.threads = o.common.threads;
  control.stop_flag = &stop_flag();
  // Progress for anything longer than a second: at most one line per second of the
  // run, the first after one second (the progress callback is serialised by MBH).
  double next_progress_s = 1.0;
  if (!o.common.quiet)
    control.progress = [&next_progress_s, &shown](const optimise::MbhProgress& p) {
      if (p.elapsed_s < next_progress_s) return;
      next_progress_s = p.elapsed_s + 1.0;
      fmt::print(stderr, "{}\n", optimise::format_progress(p, *shown));
    };
  RunOutcome r;
  r.shown = *shown;
  try {
    if (sc.program_mode()) {
      const mission::ProgramOptimisationResult p = mission::optimise_program(sc, control);
      const mission::ProgramProblem problem(sc);
      r.mbh = &p.search.mbh;
      r.local_solver = p.search.local_solver;
      r.best = &p.best.propagation;
      r.best_evaluation = &p.best_evaluation;
      r.assessment = p.assessment;
      r.constraints = &p.constraints;
      r.parameters = &p.parameters;
      r.objective_unit = problem.objective_unit();
      r.objective_kg = problem.objective_kg(p.assessment.objective);
      r.add_problem_summary = [&](output::KeyValueTable& kv) { add_program_summary(kv, sc, p.best); };
      if (sc.optimiser.refine == scenario::Refine::collocation && !signals.requested() &&
          p.search.mbh.status != optimise::MbhStatus::interrupted)
        r.refinement = refine_best_point(sc, p.search.x, p.best.final_mass_kg, o.common.quiet);
      return write_run(o, sc, *kernels, signals, r, wall0, cpu0);
    }
    const mission::OptimisationResult p = mission::optimise_ascent(sc, control);
    r.mbh = &p.mbh;
    r.local_solver = p.local_solver;
    r.best = &p.best.propagation;
    r.best_evaluation = &p.best_evaluation;
    r.assessment = p.assessment;
    r.constraints = &p.constraints;
    r.parameters = &p.parameters;
    r.objective_unit = fmt::format("GLOM / {} kg", mission::AscentProblem::objective_scale_kg);
    r.objective_kg = p.best.glom_kg;
    r.add_problem_summary = [&](output::KeyValueTable& kv) {
      add_ascent_summary(kv, sc, p.best);
      if (!p.best.reached_insertion) add_orbit_summary(kv, sc.body, p.best.propagation.final_x);  // where it ended
    };
    return write_run(o, sc, *kernels, signals, r, wall0, cpu0);
  } catch (const std::invalid_argument& e) {  // unusable options (e.g. perturb list size)
    fmt::print(stderr, "trajopt run: {}: {}\n", o.common.scenario, e.what());
    return exit_usage;
  }
}

}  // namespace trajopt::app
