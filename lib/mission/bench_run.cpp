#include "mission/bench_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "mission/ascent_optimisation.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/program_optimisation.hpp"
#include "mission/program_problem.hpp"
#include "mission/propagation_run.hpp"

namespace trajopt::mission {
namespace {

// One optimisation of either problem (parameter mode: AscentProblem, program mode:
// ProgramProblem), reduced to what the bench reports.
struct Outcome {
  bool feasible = false;
  double objective_kg = 0;  // GLOM, final mass, ... (the problem's objective in kg)
  std::vector<double> final_x;
  std::size_t propagations = 0, local_solves = 0;
  std::string failure;  // the best point's evaluation failure, if any
  double cpu_s = 0;
};

template <class Result>
void fill(Outcome& o, const optimise::MbhResult& mbh, const Result& r, const std::vector<double>& final_x) {
  o.feasible = r.assessment.feasible;
  o.final_x = final_x;
  o.propagations = mbh.evaluations;
  o.local_solves = mbh.log.size();
  o.failure = r.best_evaluation.ok ? "no feasible optimum" : r.best_evaluation.reason;
}

Outcome optimise(const scenario::Scenario& s, int threads, const std::atomic<bool>* stop) {
  OptimisationControl c;
  c.threads = threads;
  c.stop_flag = stop;
  c.record_best_trajectory = false;
  const double c0 = process_cpu_seconds();
  Outcome o;
  if (s.program_mode()) {
    const ProgramOptimisationResult r = optimise_program(s, c);
    o.cpu_s = process_cpu_seconds() - c0;
    fill(o, r.search.mbh, r, r.best.propagation.final_x);
    o.objective_kg = ProgramProblem(s).objective_kg(r.assessment.objective);
  } else {
    const OptimisationResult r = optimise_ascent(s, c);
    o.cpu_s = process_cpu_seconds() - c0;
    fill(o, r.mbh, r, r.best.propagation.final_x);
    o.objective_kg = r.best.glom_kg;
  }
  return o;
}

double distance3(const std::vector<double>& a, const std::vector<double>& b, int first) {
  if (a.size() < 6 || b.size() < 6) return std::numeric_limits<double>::quiet_NaN();
  double d = 0;
  for (int i = first; i < first + 3; ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(d);
}

}  // namespace

RunBenchReport run_bench_optimisation(const scenario::Scenario& s, const std::vector<BenchSetting>& settings,
                                      const BenchConfig& config, int threads) {
  RunBenchReport rep;
  // Not an optimisable ascent → std::invalid_argument (usage).
  if (s.program_mode())
    rep.objective = ProgramProblem(s).objective_label();
  else
    (void)AscentProblem(s);
  scenario::Scenario ref_s = s;
  BenchSetting ref_setting;
  ref_setting.method = scenario::Method::dopri87;
  ref_setting.tolerance = 1e-13;
  ref_s.integrator = integrator_for(s.integrator, ref_setting);
  rep.reference = "optimisation with " + ref_setting.label();
  auto stopped = [&] { return config.stop && config.stop->load(std::memory_order_relaxed); };
  const Outcome ref = optimise(ref_s, threads, config.stop);
  rep.reference_feasible = ref.feasible;
  rep.reference_objective_kg = ref.objective_kg;
  const auto& ref_x = ref.final_x;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  for (std::size_t i = 0; i < settings.size() && !stopped(); ++i) {
    const BenchSetting& st = settings[i];
    scenario::Scenario si = s;
    si.integrator = integrator_for(s.integrator, st);
    BenchRow br;
    br.setting = st;
    output::CpuTimeRow& r = br.row;
    r.integrator = std::string(scenario::to_string(st.method));
    r.order = order_column(st);
    r.tolerance = st.tolerance;
    r.step_s = st.method == scenario::Method::rk4 ? st.step_s : si.integrator.initial_step_s;
    r.repeats = config.repeat;
    const Outcome warm = optimise(si, threads, config.stop);  // warm-up: also gives the counts and the optimum
    std::vector<double> times;
    for (int k = 0; k < config.repeat && !stopped(); ++k) times.push_back(optimise(si, threads, config.stop).cpu_s);
    if (stopped()) break;  // this setting is incomplete: not reported
    std::sort(times.begin(), times.end());
    const std::size_t n = times.size();
    r.cpu_s_median = n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
    r.cpu_s_min = times.front();
    r.steps = static_cast<long long>(warm.propagations);
    r.rhs_evaluations = static_cast<long long>(warm.local_solves);
    br.ok = warm.feasible;
    br.status = br.ok ? "feasible" : "infeasible";
    const auto& x = warm.final_x;
    const bool comparable = br.ok && rep.reference_feasible;
    r.position_error_m = comparable ? distance3(x, ref_x, 0) : nan;
    r.velocity_error_mps = comparable ? distance3(x, ref_x, 3) : nan;
    r.mass_error_kg = comparable ? std::abs(warm.objective_kg - rep.reference_objective_kg) : nan;
    if (!br.ok) {
      ++rep.failed;
      br.message = warm.failure;
    }
    if (config.progress)
      config.progress(fmt::format("[{}/{}] {}: {} optimisation cpu median {:.4g} s, {} propagations, {} {:.6f} kg", i + 1,
                                  settings.size(), st.label(), br.status, r.cpu_s_median, r.steps, rep.objective,
                                  warm.objective_kg));
    rep.rows.push_back(std::move(br));
  }
  rep.interrupted = stopped();
  return rep;
}

}  // namespace trajopt::mission
