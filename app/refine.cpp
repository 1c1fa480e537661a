#include "refine.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "collocation/ascent_refinement.hpp"
#include "collocation/derivative_check.hpp"
#include "collocation/nlp.hpp"
#include "output/result_tables.hpp"
#include "parameters_file.hpp"
#include "scenario/load.hpp"
#include "stop_signals.hpp"
#include "summary.hpp"

namespace trajopt::app {

namespace {
collocation::AscentRefineOptions refine_options(const scenario::Scenario& s) {
  collocation::AscentRefineOptions o;
  o.error_tolerance = s.optimiser.refine_tolerance;
  return o;
}
}  // namespace

RefineOutcome refine_best_point(const scenario::Scenario& s, const std::vector<double>& x,
                                double parametrised_final_mass_kg, bool quiet, const char* command) {
  RefineOutcome out;
  std::shared_ptr<collocation::AscentRefinement> r;
  std::string failure;
  try {
    r = std::make_shared<collocation::AscentRefinement>(collocation::refine_ascent(s, x, refine_options(s)));
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!r) {
    fmt::print(stderr, "trajopt {}: {}: refinement not done: {}\n", command, s.name, failure);
    out.add_summary = [failure](output::KeyValueTable& kv) {
      kv.set("refine_status", "failed").set("refine_message", failure);
    };
    return out;
  }
  out.files = {{"refined_trajectory.csv", output::trajectory_table(r->trajectory).text()},
               {"refined_controls.csv", collocation::controls_table(r->controls).text()},
               {"refine_log.csv", collocation::refine_log_table(r->log).text()}};
  const auto& last = r->log.back();
  out.converged = r->success && r->verified;
  out.add_summary = [r, parametrised_final_mass_kg, last](output::KeyValueTable& kv) {
    kv.set("refine_status", r->success ? "converged" : "not_converged");
    if (!r->success) kv.set("refine_message", r->message);
    kv.set("refined_final_mass_kg", r->final_mass_kg);
    kv.set("refined_cutoff_s", r->final_time_s);
    kv.set("refined_gain_kg", r->final_mass_kg - parametrised_final_mass_kg);
    kv.set("refine_mesh_iterations", static_cast<long long>(r->log.size()));
    kv.set("refine_intervals", static_cast<long long>(last.intervals));
    kv.set("refine_nlp_variables", static_cast<long long>(last.variables));
    kv.set("refine_nlp_constraints", static_cast<long long>(last.constraints));
    kv.set("refine_max_relative_error", last.max_error);
    long long iterations = 0;
    for (const auto& l : r->log) iterations += l.ipopt_iterations;
    kv.set("refine_ipopt_iterations", iterations);
    kv.set("refine_cpu_s", r->cpu_s);
    for (const auto& e : r->elements) {
      kv.set("refined_" + e.name, e.collocation);
      if (std::isfinite(e.propagated)) kv.set("refined_propagated_" + e.name, e.propagated);
    }
    kv.set("refined_propagated_final_mass_kg", r->propagated_final_mass_kg);
    kv.set("refined_propagated_max_dynamic_pressure_pa", r->propagated_path.max_dynamic_pressure_pa);
    kv.set("refined_propagated_max_acceleration_mps2", r->propagated_path.max_sensed_acceleration_mps2);
    kv.set("refine_verified", r->verified ? "yes" : "no");
    if (!r->verified) kv.set("refine_verification", r->verification);
  };
  if (!quiet || !r->success || !r->verified) {
    fmt::print(stderr,
               "refine {}: {} final mass {:.4f} kg at cutoff {:.4f} s ({:+.4f} kg over the parametrised {:.4f} kg), "
               "{} mesh iterations, {} intervals, NLP {} variables / {} constraints, relative error {:.2g}, "
               "CPU {:.2f} s\n",
               s.name, r->success ? "converged:" : "NOT converged (" + r->message + "):", r->final_mass_kg,
               r->final_time_s, r->final_mass_kg - parametrised_final_mass_kg, parametrised_final_mass_kg,
               r->log.size(), last.intervals, last.variables, last.constraints, last.max_error, r->cpu_s);
    if (!r->verified) fmt::print(stderr, "refine {}: re-propagation: {}\n", s.name, r->verification);
  }
  return out;
}

int check_collocation_derivatives(const scenario::Scenario& s) {
  try {
    const collocation::AscentCollocation ac = collocation::ascent_collocation(s, [&] {
      std::vector<double> x;
      for (const auto& v : s.design->variables) x.push_back(v.value);
      return x;
    }(), refine_options(s));
    const collocation::Nlp nlp(ac.problem, ac.guess);
    const collocation::JacobianCheck c = collocation::check_jacobian(nlp, nlp.start());
    fmt::print("collocation Jacobian vs central differences at the initial guess ({}): {} variables, {} constraints, "
               "{} nonzeros\n",
               s.name, nlp.variables(), nlp.constraints(), nlp.nonzeros());
    fmt::print("max relative difference {:.3g} (row {}, column {}: exact {:.10g}, differences {:.10g}), max absolute "
               "{:.3g}; {} entries outside the pattern differ\n",
               c.max_rel_error, c.worst_row, c.worst_col, c.worst_exact, c.worst_fd, c.max_abs_error, c.outside);
    return c.max_rel_error < 1e-6 && c.outside == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "trajopt run: --check-gradients: {}\n", e.what());
    return 1;
  }
}

namespace {

[[noreturn]] void bad_input(const std::string& m) { throw std::invalid_argument(m); }

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The parametrised optimum of a `run` result folder on scenario s: its design point (from
// parameters.csv, every design variable once, within its bounds) and final mass (summary.csv).
// Throws std::invalid_argument "FILE[:LINE]: [KEY: ]message".
std::pair<std::vector<double>, double> best_design_of(const scenario::Scenario& s, const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) bad_input(fmt::format("--from {}: no such result folder", dir.string()));
  const auto summary_path = dir / "summary.csv", params_path = dir / "parameters.csv";
  for (const auto& p : {summary_path, params_path})
    if (!std::filesystem::is_regular_file(p, ec))
      bad_input(fmt::format("--from {}: no {} (not a result folder of `trajopt run`)", dir.string(),
                            p.filename().string()));
  std::map<std::string, std::pair<std::string, std::size_t>> kv;  // key → (value, line)
  try {
    const output::CsvDocument doc = output::parse_csv(slurp(summary_path));
    for (std::size_t i = 0; i < doc.rows.size(); ++i)
      if (doc.rows[i].size() >= 2) kv.emplace(doc.rows[i][0], std::make_pair(doc.rows[i][1], i + 2));
  } catch (const std::exception& e) {
    bad_input(fmt::format("{}:{}", summary_path.string(), e.what()));
  }
  auto key = [&](const char* k) {
    const auto it = kv.find(k);
    if (it == kv.end()) bad_input(fmt::format("{}: {}: missing", summary_path.string(), k));
    return it->second;
  };
  if (const auto [name, line] = key("scenario"); name != s.name)
    bad_input(fmt::format("{}:{}: scenario: the result folder is of scenario '{}', not '{}'", summary_path.string(), line,
                          name, s.name));
  if (const auto [cmd, line] = key("command"); cmd != "run")
    bad_input(fmt::format("{}:{}: command: '{}', not the result of `trajopt run`", summary_path.string(), line, cmd));
  const auto [mass, mass_line] = key("final_mass_kg");
  const std::optional<double> m = output::parse_number(mass);
  if (!m || !std::isfinite(*m))
    bad_input(fmt::format("{}:{}: final_mass_kg: '{}' is not a finite number", summary_path.string(), mass_line, mass));

  std::vector<ParameterValue> rows;
  try {
    rows = read_parameters_file(params_path.string());
  } catch (const std::exception& e) {
    bad_input(e.what());
  }
  const auto& vars = s.design->variables;
  std::vector<double> x(vars.size(), std::nan(""));
  for (const auto& row : rows) {
    std::size_t k = 0;
    while (k < vars.size() && vars[k].name != row.name) ++k;
    if (k == vars.size())
      bad_input(fmt::format("{}:{}: {}: not a design variable of scenario '{}'", params_path.string(), row.line, row.name,
                            s.name));
    if (!(row.value >= vars[k].lower && row.value <= vars[k].upper))
      bad_input(fmt::format("{}:{}: {}: {} is outside the scenario's bounds [{}, {}]", params_path.string(), row.line,
                            row.name, row.value, vars[k].lower, vars[k].upper));
    x[k] = row.value;
  }
  for (std::size_t k = 0; k < vars.size(); ++k)
    if (!std::isfinite(x[k]))
      bad_input(fmt::format("{}: {}: the design variable has no row", params_path.string(), vars[k].name));
  return {x, *m};
}

}  // namespace

int run_refine(const RefineOptions& o) {
  scenario::Scenario sc;
  std::vector<double> x;
  double parametrised = 0;
  try {
    std::vector<std::string> sets = o.common.sets;
    sets.push_back("optimiser.refine=collocation");
    sc = scenario::load_scenario(o.common.scenario, sets);
    std::tie(x, parametrised) = best_design_of(sc, o.from_dir);
  } catch (const std::exception& e) {  // ScenarioError (file:line: key message), a bad result folder
    fmt::print(stderr, "trajopt refine: {}\n", e.what());
    return exit_usage;
  }
  const std::filesystem::path out = output_dir(o.common, sc, "refine");
  if (!output_dir_usable("refine", out)) return exit_usage;
  const double wall0 = wall_seconds();
  RefineOutcome r = refine_best_point(sc, x, parametrised, o.common.quiet, "refine");
  output::KeyValueTable summary;
  begin_summary(summary, sc, "refine");
  summary.set("refined_from", o.from_dir);
  summary.set("final_mass_kg", parametrised);
  if (r.add_summary) r.add_summary(summary);
  summary.set("wall_s", wall_seconds() - wall0);
  output::FileSet files = r.files;
  files.push_back({"summary.csv", summary.text()});
  if (const int written = write_result_set("refine", out, files, sc); written != exit_ok) return written;
  return r.converged ? exit_ok : exit_failed;
}

}  // namespace trajopt::app
