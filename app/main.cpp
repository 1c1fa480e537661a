// trajopt — batch trajectory optimiser for rocket ascent. Command-line parsing and dispatch only;
// each subcommand lives in its own file.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "commands.hpp"

namespace {

using namespace trajopt::app;

constexpr const char* scenario_help = "scenario file (.yaml or .ini; - reads YAML from standard input)";

void add_common(CLI::App* cmd, CommonOptions& o, bool with_scenario = true) {
  if (with_scenario) cmd->add_option("scenario", o.scenario, scenario_help)->required();
  cmd->add_option("--out", o.out_dir, "output directory (default results/<scenario name>/)");
  cmd->add_option("--set", o.sets, "override a scenario key: --set integrator.method=tsi (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--threads", o.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet,-q", o.quiet, "no progress on stderr");
}

}  // namespace

int main(int argc, char** argv) {
  record_command_line(argc, argv);
  CLI::App app{"trajopt — batch trajectory optimiser for rocket ascent (Mars Ascent Vehicle)", "trajopt"};
  app.set_version_flag("--version", std::string("trajopt ") + TRAJOPT_VERSION);
  app.require_subcommand(1);

  RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "optimise the ascent (MBH around SLSQP/Ipopt) and write all results");
  add_common(run_cmd, run.common);
  run_cmd->add_option("--seed", run.seed, "random seed (overrides optimiser.seed)");
  run_cmd->add_flag("--check-gradients", run.check_gradients,
                    "print, per variable, the largest relative difference between the exact derivatives and central "
                    "differences at the start point, and exit (no optimisation, nothing written)");

  PropagateOptions prop;
  auto* prop_cmd = app.add_subcommand("propagate", "propagate the nominal (or given) parameters once");
  add_common(prop_cmd, prop.common);
  prop_cmd->add_option("--params", prop.params_csv, "parameters.csv of an earlier run, or a name,value file")
      ->check(CLI::ExistingFile);

  BenchOptions bench;
  auto* bench_cmd = app.add_subcommand("bench", "CPU time and accuracy per integrator/order/tolerance");
  add_common(bench_cmd, bench.common);
  bench_cmd->add_option("--integrators", bench.integrators, "rk4,rkf45,rkf78,dopri87,tsi")->delimiter(',');
  bench_cmd->add_option("--orders", bench.orders, "TSI orders, e.g. 10,15,20")->delimiter(',');
  bench_cmd->add_option("--tolerances", bench.tolerances, "e.g. 1e-6,1e-8,1e-10")->delimiter(',');
  bench_cmd->add_option("--steps", bench.steps, "RK4 step sizes [s], e.g. 0.1,0.05")->delimiter(',');
  bench_cmd->add_option("--repeat", bench.repeat, "timed repetitions per setting (median reported)")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--mode", bench.mode, "propagate | run")->check(CLI::IsMember({"propagate", "run"}));

  CommonOptions check;
  auto* check_cmd = app.add_subcommand("check", "validate a scenario and print it fully resolved (YAML)");
  check_cmd->add_option("scenario", check.scenario, scenario_help)->required();
  check_cmd->add_option("--set", check.sets, "override a scenario key (repeatable)");

  SweepOptions sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "run a trade study: every case of a sweep file's axes, in parallel, resumable");
  sweep_cmd->add_option("sweep", sweep.sweep_file, "sweep file (.yaml)");
  sweep_cmd->add_option("--out", sweep.out_dir, "sweep directory (default results/<sweep name>/)");
  sweep_cmd->add_option("--jobs,-j", sweep.jobs, "cases at a time (default: cores / sweep.threads_per_case)")
      ->check(CLI::PositiveNumber);
  sweep_cmd->add_flag("--yes", sweep.yes, "run sweeps of more than 10000 cases");
  sweep_cmd->add_option("--emit", sweep.emit, "slurm: write the sbatch job-array and merge scripts, run nothing")
      ->check(CLI::IsMember({"slurm"}));
  sweep_cmd->add_option("--merge", sweep.merge_dir, "rebuild DIR/cases.csv from its case folders");
  sweep_cmd->add_flag("--array-task", sweep.array_task, "run the cases of Slurm array task SLURM_ARRAY_TASK_ID");
  sweep_cmd->add_flag("--quiet,-q", sweep.quiet, "no progress on stderr");

  DiffOptions diff;
  auto* diff_cmd = app.add_subcommand("diff", "compare two CSV files cell by cell (golden outputs)");
  diff_cmd->add_option("expected", diff.expected, "expected (golden) CSV")->required();
  diff_cmd->add_option("actual", diff.actual, "actual CSV")->required();
  diff_cmd->add_option("--rtol", diff.rtol, "relative tolerance (default 1e-9)");
  diff_cmd->add_option("--atol", diff.atol, "absolute tolerance (default 0)");

  FitAtmosphereOptions fit;
  auto* fit_cmd = app.add_subcommand("fit-atmosphere", "fit a tabulated atmosphere (CSV) into a scenario atmosphere block (YAML)");
  fit_cmd->add_option("table", fit.table, "CSV: altitude_km|altitude_m, temperature_k, density_kgpm3[, latitude_deg, longitude_deg]")
      ->required();
  fit_cmd->add_option("--out", fit.out, "atmosphere YAML to write (default <table stem>_fit.yaml)");
  fit_cmd->add_option("--report", fit.report, "fit report CSV (default <out stem>_report.csv)");
  fit_cmd->add_option("--model", fit.model, "polynomial (the published fit's sections, exp(poly)) | bspline (cubic, C2)")
      ->check(CLI::IsMember({"polynomial", "bspline"}));
  fit_cmd->add_option("--continuity", fit.continuity, "polynomial sections: none | value | slope")
      ->check(CLI::IsMember({"none", "value", "slope"}));
  fit_cmd->add_option("--solver", fit.solver, "bspline: spqr | cholmod (normal equations)")->check(CLI::IsMember({"spqr", "cholmod"}));
  fit_cmd->add_option("--criteria", fit.criteria,
                      "KEY=VALUE,...: std_factor, max_factor, max_order, max_density_order, window_km, min_section_km, "
                      "temperature_spread_k, log_density_spread, density_spread_kgpm3, density_std_spread_kgpm3")
      ->delimiter(',');
  fit_cmd->add_option("--temperature-breaks", fit.temperature_breaks_km, "fixed interior section breaks [km]")->delimiter(',');
  fit_cmd->add_option("--temperature-orders", fit.temperature_orders, "fixed order per temperature section")->delimiter(',');
  fit_cmd->add_option("--density-order", fit.density_order, "fixed order of ln rho (default automatic)")->check(CLI::Range(1, 20));
  fit_cmd->add_option("--smoothing", fit.smoothing, "bspline penalty weight (default 1e-3)")->check(CLI::NonNegativeNumber);
  fit_cmd->add_option("--knot-spacing", fit.knot_spacing_km, "bspline initial knot spacing [km] (default 20)")->check(CLI::PositiveNumber);
  fit_cmd->add_option("--upper-scale-height", fit.upper_scale_height_m, "density scale height above the table [m] (default 25000)")
      ->check(CLI::PositiveNumber);
  fit_cmd->add_option("--latitude", fit.latitude, "launch-site curve latitude [deg]")->expected(1);
  fit_cmd->add_option("--longitude", fit.longitude, "launch-site curve longitude [deg]")->expected(1);
  fit_cmd->add_flag("--quiet,-q", fit.quiet, "no summary on stdout");

  RefineOptions refine;
  auto* refine_cmd = app.add_subcommand("refine", "refine the best design of an earlier run by direct collocation (free steering)");
  add_common(refine_cmd, refine.common);
  refine_cmd->add_option("--from", refine.from_dir, "result folder of `trajopt run` on the same scenario")->required();

  // A first word that is no command: say so (CLI11 would only say "A subcommand is required").
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      fmt::print(stderr, "trajopt: unknown command '{}' (commands: {})\nRun 'trajopt --help' for usage.\n", argv[1], names);
      return exit_usage;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // prints help on stdout, 0
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "trajopt: {}\nRun 'trajopt --help' for usage.\n", e.what());
    return exit_usage;
  }

  try {
    if (*run_cmd) return run_optimise(run);
    if (*prop_cmd) return run_propagate(prop);
    if (*bench_cmd) return run_bench(bench);
    if (*refine_cmd) return run_refine(refine);
    if (*check_cmd) return run_check(check);
    if (*sweep_cmd) return run_sweep(sweep);
    if (*diff_cmd) return run_diff(diff);
    if (*fit_cmd) return run_fit_atmosphere(fit);
  } catch (const std::exception& e) {
    // Last line of defence: every expected failure is handled inside the commands.
    fmt::print(stderr, "trajopt: internal error: {}\n", e.what());
    return exit_failed;
  }
  return exit_usage;
}
