#include "refine.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "collocation/ascent_refinement.hpp"
#include "collocation/derivative_check.hpp"
#include "collocation/nlp.hpp"
#include "output/result_tables.hpp"

namespace trajopt::app {

namespace {
collocation::AscentRefineOptions refine_options(const scenario::Scenario& s) {
  collocation::AscentRefineOptions o;
  o.error_tolerance = s.optimiser.refine_tolerance;
  return o;
}
}  // namespace

RefineOutcome refine_best_point(const scenario::Scenario& s, const std::vector<double>& x,
                                double parametrised_final_mass_kg, bool quiet) {
  RefineOutcome out;
  std::shared_ptr<collocation::AscentRefinement> r;
  std::string failure;
  try {
    r = std::make_shared<collocation::AscentRefinement>(collocation::refine_ascent(s, x, refine_options(s)));
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!r) {
    fmt::print(stderr, "trajopt run: {}: refinement not done: {}\n", s.name, failure);
    out.add_summary = [failure](output::KeyValueTable& kv) {
      kv.set("refine_status", "failed").set("refine_message", failure);
    };
    return out;
  }
  out.files = {{"refined_trajectory.csv", output::trajectory_table(r->trajectory).text()},
               {"refined_controls.csv", collocation::controls_table(r->controls).text()},
               {"refine_log.csv", collocation::refine_log_table(r->log).text()}};
  const auto& last = r->log.back();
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

}  // namespace trajopt::app
