#include "mission/ascent_optimisation.hpp"

#include <algorithm>
#include <memory>
#include <mutex>

#include <fmt/format.h>

#include "mission/ascent_problem.hpp"
#include "mission/ascent_sensitivity.hpp"
#include "mission/tsi_warmup.hpp"
#include "optimise/ipopt_solver.hpp"
#include "optimise/nlopt_slsqp.hpp"

namespace trajopt::mission {
namespace {

optimise::LocalOptions local_options(const scenario::Optimiser& o) {
  optimise::LocalOptions l;
  l.constraint_tolerance = o.constraint_tolerance;
  l.xtol_rel = o.xtol_rel;
  l.ftol_rel = o.ftol_rel;
  l.max_evaluations = static_cast<std::size_t>(o.local_max_evaluations);
  l.max_iterations = o.local_max_evaluations;  // never the binding limit: every iteration costs ≥ 1 evaluation
  if (o.local_max_iterations > 0) l.max_gradients = static_cast<std::size_t>(o.local_max_iterations);
  switch (o.gradient) {
    case scenario::Gradient::automatic:
    case scenario::Gradient::exact: l.gradient = optimise::GradientMode::automatic; break;
    case scenario::Gradient::forward: l.gradient = optimise::GradientMode::forward; break;
    case scenario::Gradient::central: l.gradient = optimise::GradientMode::central; break;
  }
  return l;
}

optimise::MbhOptions mbh_options(const scenario::Scenario& s, const optimise::Problem& p, const OptimisationControl& c) {
  const scenario::Optimiser& o = s.optimiser;
  optimise::MbhOptions m;
  m.stop = static_cast<unsigned>(o.stop);
  m.perturb = o.perturb;
  // A list has one value per active parameter; the reserve (last variable) gets the largest.
  if (m.perturb.size() > 1 && m.perturb.size() + 1 == p.dimension())
    m.perturb.push_back(*std::max_element(o.perturb.begin(), o.perturb.end()));
  switch (o.perturbation) {
    case scenario::Perturbation::uniform: m.perturbation = optimise::Perturbation::uniform; break;
    case scenario::Perturbation::cauchy: m.perturbation = optimise::Perturbation::cauchy; break;
    case scenario::Perturbation::pareto: m.perturbation = optimise::Perturbation::bipolar_pareto; break;
  }
  m.max_hops = static_cast<std::size_t>(o.hops);
  m.max_evaluations = static_cast<std::size_t>(o.max_evaluations);
  m.max_wall_s = o.max_wall_s;
  if (s.integrator.method == scenario::Method::tsi && s.integrator.tsi_compile) {
    // Kernels first met inside the search are compiled there: that time (summed over the
    // threads that compile) is not charged to max_wall_s, so a cold and a warm kernel cache
    // give the same search.
    const double at_start = kernels_compiled_so_far().compile_s;
    m.uncounted_s = [at_start] { return kernels_compiled_so_far().compile_s - at_start; };
  }
  m.chains = static_cast<unsigned>(o.chains);
  m.threads = static_cast<unsigned>(c.threads);
  m.seed = o.seed;
  m.constraint_tolerance = o.constraint_tolerance;
  m.stop_flag = c.stop_flag;
  return m;
}

}  // namespace

SearchResult search(const optimise::Problem& problem, std::vector<double> x0, const scenario::Scenario& s,
                    const OptimisationControl& control) {
  if (s.optimiser.gradient == scenario::Gradient::exact && !problem.has_gradient()) {
    static std::once_flag warned;  // once per process (a sweep runs many cases)
    std::call_once(warned, [&] {
      fmt::print(stderr, "trajopt: warning: optimiser.gradients exact is not available ({}): forward differences instead\n",
                 sensitivities_unavailable(s));
    });
  }
  const auto& opt = s.optimiser;
  const optimise::LocalOptions lo = local_options(opt);
  std::unique_ptr<optimise::LocalSolver> local;
  if (opt.local == scenario::LocalSolver::ipopt)
    local = std::make_unique<optimise::IpoptSolver>(lo);
  else
    local = std::make_unique<optimise::NloptSlsqp>(lo);
  optimise::MbhOptions mo = mbh_options(s, problem, control);
  mo.x0 = std::move(x0);  // chain 0 starts its first funnel from the scenario's values
  optimise::Mbh mbh(*local, mo);
  if (control.progress) mbh.set_progress(control.progress);
  SearchResult r;
  r.local_solver = local->name();
  r.mbh = mbh.evolve(problem);
  r.x = r.mbh.x.empty() ? mo.x0 : r.mbh.x;  // interrupted before the first local solve finished
  return r;
}

OptimisationResult optimise_ascent(const scenario::Scenario& s, const OptimisationControl& control) {
  const AscentProblem problem(s);
  SearchResult found = search(problem, problem.nominal_point(), s, control);
  OptimisationResult r;
  r.mbh = std::move(found.mbh);
  r.x = std::move(found.x);
  r.local_solver = std::move(found.local_solver);
  r.best = problem.ascent(r.x.data(), control.record_best_trajectory);
  r.best_evaluation = problem.evaluation_of(r.x.data(), r.best);
  r.assessment = optimise::assess(r.best_evaluation, s.optimiser.constraint_tolerance);
  r.constraints = problem.constraint_records(r.x.data(), r.best);
  r.parameters = problem.parameter_rows(r.x.data());
  return r;
}

}  // namespace trajopt::mission
