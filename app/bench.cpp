// `trajopt bench SCENARIO [--integrators L] [--orders L] [--tolerances L] [--steps L] [--repeat N]
//                         [--mode propagate|run] [--out DIR] [--set K=V]... [--quiet]`
// CPU time and final-state accuracy per integrator setting (docs/performance.md); the work is done by
// mission::run_bench (lib/mission/bench.hpp). Writes cpu_times.csv and summary.csv (and
// scenario.yaml) as one result set, by default into results/<name>.bench/.
// Exit codes: 0 done (individual settings may have failed: NaN errors in their rows, listed in
// summary.csv); 1 no usable reference solution (files still written); 2 invalid input/usage;
// 130 SIGINT/SIGTERM (the settings completed so far are written, status interrupted).
// Settings run one after another on one thread (thread CPU time; --threads is not used).
// --mode run times complete optimisations instead (MBH threads: --threads; process CPU time).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "bench_lists.hpp"
#include "commands.hpp"
#include "machine_info.hpp"
#include "mission/bench.hpp"
#include "mission/bench_run.hpp"
#include "optimise/mbh.hpp"
#include "output/atomic_file.hpp"
#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "scenario/load.hpp"
#include "stop_signals.hpp"
#include "summary.hpp"

namespace trajopt::app {
namespace {

// The cpu_times.csv rows of a bench and the failed settings, "label: status (message); ...".
struct BenchTable {
  std::vector<output::CpuTimeRow> rows;
  std::string failures;
};
BenchTable collect(const std::vector<mission::BenchRow>& rows) {
  BenchTable t;
  for (const auto& r : rows) {
    t.rows.push_back(r.row);
    if (!r.ok)
      t.failures += (t.failures.empty() ? "" : "; ") + r.setting.label() + ": " + r.status + " (" + r.message + ")";
  }
  return t;
}

// Summary lines both modes share, then cpu_times.csv and summary.csv written as one result set.
// Returns exit_ok, or exit_write_failed (after printing why) when the files cannot be written.
int write_bench_files(const BenchOptions& o, const scenario::Scenario& sc, const BenchTable& t, int failed,
                       const char* cpu_clock, double wall0, output::KeyValueTable& kv, std::filesystem::path& out) {
  const MachineInfo mi = machine_info();
  kv.set("settings", static_cast<long long>(t.rows.size())).set("failed_settings", static_cast<long long>(failed));
  kv.set("failures", t.failures);
  kv.set("repeats", o.repeat).set("warmup_runs", 1).set("cpu_clock", cpu_clock);
  kv.set("machine_nproc", static_cast<long long>(mi.nproc)).set("machine_cpu_model", mi.cpu_model);
  kv.set("wall_s", wall_seconds() - wall0);
  out = output_dir(o.common, sc, "bench");
  return write_result_set("bench", out, {{"cpu_times.csv", output::cpu_times_table(t.rows).text()}, {"summary.csv", kv.text()}},
                          sc);
}

// --mode run: complete optimisations per setting (lib/mission/bench_run.hpp says what each
// cpu_times.csv column means in this mode; summary.csv repeats it).
int bench_optimisations(const BenchOptions& o, const scenario::Scenario& sc,
                        const std::vector<mission::BenchSetting>& settings, const mission::BenchConfig& cfg,
                        double wall0) {
  mission::RunBenchReport rep;
  try {
    rep = mission::run_bench_optimisation(sc, settings, cfg, o.common.threads);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "trajopt bench: {}: {}\n", o.common.scenario, e.what());
    return exit_usage;
  }
  const BenchTable table = collect(rep.rows);
  output::KeyValueTable kv;
  begin_summary(kv, sc, "bench");
  if (!rep.reference_feasible) kv.set("status", "reference_failed");
  if (rep.interrupted) kv.set("status", "interrupted");
  kv.set("mode", "run").set("reference", rep.reference);
  kv.set("reference_feasible", rep.reference_feasible ? "true" : "false")
      .set("reference_" + rep.objective + "_kg", rep.reference_objective_kg);
  kv.set("columns",
         "cpu_s = process CPU time of one whole optimisation; steps = propagations; rhs_evaluations = local "
         "solves; position/velocity_error = final state of the optimum vs the reference optimum; mass_error_kg = "
         "|" + rep.objective + " - reference " + rep.objective + "|");
  kv.set("threads", static_cast<long long>(optimise::effective_threads(static_cast<unsigned>(o.common.threads),
                                                                         static_cast<unsigned>(sc.optimiser.chains))));
  kv.set("threads_requested", static_cast<long long>(o.common.threads));
  kv.set("chains", static_cast<long long>(sc.optimiser.chains));
  kv.set("hops", static_cast<long long>(sc.optimiser.hops)).set("seed", std::to_string(sc.optimiser.seed));
  std::filesystem::path out;
  if (const int written = write_bench_files(o, sc, table, rep.failed, "process CPU time (CLOCK_PROCESS_CPUTIME_ID)",
                                            wall0, kv, out);
      written != exit_ok)
    return written;
  if (!o.common.quiet)
    fmt::print(stderr, "bench {} (run mode): {} settings ({} infeasible) → {}\n", sc.name, rep.rows.size(), rep.failed,
               out.string());
  if (rep.interrupted) return exit_interrupted;
  return rep.reference_feasible ? exit_ok : exit_failed;
}

}  // namespace

int run_bench(const BenchOptions& o) {
  if (o.repeat < 1) {
    fmt::print(stderr, "trajopt bench: --repeat must be ≥ 1\n");
    return exit_usage;
  }
  scenario::Scenario sc;
  std::vector<mission::BenchSetting> settings;
  try {
    settings = mission::bench_settings(parse_bench_lists(o.integrators, o.orders, o.tolerances, o.steps));
    sc = scenario::load_scenario(o.common.scenario, o.common.sets);
  } catch (const std::exception& e) {  // ScenarioError, BenchListError
    fmt::print(stderr, "trajopt bench: {}\n", e.what());
    return exit_usage;
  }
  if (!output_dir_usable("bench", output_dir(o.common, sc, "bench"))) return exit_usage;
  const double wall0 = wall_seconds();
  StopSignals signals;
  mission::BenchConfig cfg;
  cfg.repeat = o.repeat;
  cfg.stop = &stop_flag();
  if (!o.common.quiet)
    cfg.progress = [&](std::string_view line) { fmt::print(stderr, "bench {}: {}\n", sc.name, line); };
  if (o.mode == "run") return bench_optimisations(o, sc, settings, cfg, wall0);
  mission::BenchReport rep;
  try {
    rep = mission::run_bench(sc, settings, cfg);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "trajopt bench: {}: {}\n", o.common.scenario, e.what());
    return exit_usage;
  }

  const BenchTable table = collect(rep.rows);
  const auto& ref = rep.reference;
  output::KeyValueTable kv;
  begin_summary(kv, sc, "bench");
  if (!ref.ok) kv.set("status", "reference_failed");
  if (rep.interrupted) kv.set("status", "interrupted");
  kv.set("mode", o.mode).set("system", rep.system);
  kv.set("threads", 1);  // the settings run one after another on one thread
  if (rep.insertion_reserve_kg >= 0) kv.set("insertion_reserve_kg", rep.insertion_reserve_kg);
  kv.set("reference", ref.used == "cross_check" ? ref.cross_check : ref.used == "primary" ? ref.method : "none");
  kv.set("reference_primary", ref.method).set("reference_primary_status", ref.primary.status);
  kv.set("reference_primary_steps", ref.primary.steps);
  kv.set("reference_cross_check", ref.cross_check).set("reference_cross_check_status", ref.secondary.status);
  kv.set("reference_cross_check_steps", ref.secondary.steps);
  kv.set("reference_disagreement_position_m", ref.candidates_difference.position_m);
  kv.set("reference_disagreement_velocity_mps", ref.candidates_difference.velocity_mps);
  kv.set("reference_disagreement_mass_kg", ref.candidates_difference.mass_kg);
  kv.set("reference_final_time_s", ref.state().t_s);
  // Kept fixed across the settings (only method/order/tolerance/step vary):
  kv.set("atol_position_m", sc.integrator.atol_position_m).set("atol_velocity_mps", sc.integrator.atol_velocity_mps);
  kv.set("atol_mass_kg", sc.integrator.atol_mass_kg).set("adaptive_initial_step_s", sc.integrator.initial_step_s);
  std::filesystem::path out;
  if (const int written = write_bench_files(o, sc, table, rep.failed, "thread CPU time (CLOCK_THREAD_CPUTIME_ID)",
                                            wall0, kv, out);
      written != exit_ok)
    return written;
  if (!o.common.quiet)
    fmt::print(stderr, "bench {}: {} settings ({} failed), reference {} → {}\n", sc.name, rep.rows.size(), rep.failed,
               ref.used, out.string());
  if (rep.interrupted) return exit_interrupted;
  return ref.ok ? exit_ok : exit_failed;
}

}  // namespace trajopt::app
