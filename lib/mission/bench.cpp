#include "mission/bench.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "integrators/propagate.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/stepper_factory.hpp"
#include "mission/systems.hpp"
#include "mission/trajectory_rows.hpp"
#include "output/csv.hpp"
#include "ode/ascent.hpp"

namespace trajopt::mission {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string g(double v) { return fmt::format("{:g}", v); }

// ---- one propagation to the final state ------------------------------------------------------
template <class Sys>
FinalState propagate_final(const Sys& sys, const scenario::Integrator& ig,
                           const Eigen::Matrix<double, Sys::N, 1>& x0, double t_end, double* cpu_s,
                           const std::atomic<bool>* stop) {
  integrators::PropagateOptions opt;
  opt.stop = stop;
  opt.t_end = t_end;
  opt.sample_step_s = 0.0;
  opt.max_steps = ig.max_steps;
  opt.initial_step_s = ig.initial_step_s;
  const double c0 = thread_cpu_seconds();
  auto r = with_stepper<Sys>(ig, [&](auto& stepper) { return integrators::propagate(sys, stepper, 0.0, x0, opt); });
  const double c1 = thread_cpu_seconds();
  if (cpu_s) *cpu_s = c1 - c0;
  FinalState f;
  f.ok = r.success();
  f.status = std::string(integrators::to_string(r.status));
  f.message = r.message;
  f.t_s = r.t;
  const output::TrajectoryRow row = trajectory_row(sys, r.t, r.x, r.mode);
  f.position_m[0] = row.x_m;
  f.position_m[1] = row.y_m;
  f.position_m[2] = row.z_m;
  f.velocity_mps[0] = row.vx_mps;
  f.velocity_mps[1] = row.vy_mps;
  f.velocity_mps[2] = row.vz_mps;
  f.mass_kg = row.mass_kg;
  f.steps = r.counters.steps;
  f.rejected_steps = r.counters.rejected_steps;
  f.rhs_evaluations = r.counters.rhs_evaluations;
  return f;
}

double median(std::vector<double> v) {
  if (v.empty()) return nan;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

scenario::Integrator reference_integrator(const scenario::Integrator& base, scenario::Method m, int order, double tol) {
  scenario::Integrator ig = base;
  ig.method = m;
  ig.order = order;
  ig.rtol = tol;
  ig.atol_position_m = 1e-9;
  ig.atol_velocity_mps = 1e-12;
  ig.atol_mass_kg = 1e-12;
  ig.min_step_s = std::min(base.min_step_s, 1e-12);
  return ig;
}

template <class Sys>
void bench_system(const Sys& sys, const Eigen::Matrix<double, Sys::N, 1>& x0, double t_end, const scenario::Scenario& s,
                  const std::vector<BenchSetting>& settings, const BenchConfig& cfg, BenchReport& rep) {
  // Reference: two different methods at far tighter settings than any row.
  auto& ref = rep.reference;
  const auto ig1 = reference_integrator(s.integrator, scenario::Method::dopri87, 0, 1e-14);
  const auto ig2 = reference_integrator(s.integrator, scenario::Method::tsi, 30, 1e-15);
  ref.method = "dopri87 rtol=1e-14 atol_position_m=1e-09 atol_velocity_mps=1e-12 atol_mass_kg=1e-12";
  ref.cross_check = "tsi order=30 tolerance=1e-15 atol_position_m=1e-09 atol_velocity_mps=1e-12 atol_mass_kg=1e-12";
  if (cfg.progress) cfg.progress("reference: " + ref.method);
  ref.primary = propagate_final(sys, ig1, x0, t_end, nullptr, cfg.stop);
  if (cfg.progress) cfg.progress("reference cross-check: " + ref.cross_check);
  ref.secondary = propagate_final(sys, ig2, x0, t_end, nullptr, cfg.stop);
  ref.used = ref.primary.ok ? "primary" : ref.secondary.ok ? "cross_check" : "none";
  ref.ok = ref.used != "none";
  ref.candidates_difference = (ref.primary.ok && ref.secondary.ok) ? difference(ref.primary, ref.secondary)
                                                                   : StateDifference{nan, nan, nan};
  auto stopped = [&] { return cfg.stop && cfg.stop->load(std::memory_order_relaxed); };
  const int n = static_cast<int>(settings.size());
  for (int i = 0; i < n && !stopped(); ++i) {
    const BenchSetting& st = settings[static_cast<std::size_t>(i)];
    const auto ig = integrator_for(s.integrator, st);
    BenchRow br;
    br.setting = st;
    const FinalState warm = propagate_final(sys, ig, x0, t_end, nullptr, cfg.stop);  // warm-up: counters, final state
    std::vector<double> times;
    times.reserve(static_cast<std::size_t>(cfg.repeat));
    for (int k = 0; k < cfg.repeat && !stopped(); ++k) {
      double c = 0.0;
      propagate_final(sys, ig, x0, t_end, &c, cfg.stop);
      times.push_back(c);
    }
    if (stopped()) break;  // this setting is incomplete: not reported
    auto& r = br.row;
    r.integrator = std::string(scenario::to_string(st.method));
    r.order = order_column(st);
    r.tolerance = st.method == scenario::Method::rk4 ? 0.0 : st.tolerance;
    r.step_s = ig.initial_step_s;
    r.repeats = cfg.repeat;
    r.cpu_s_median = median(times);
    r.cpu_s_min = times.empty() ? nan : *std::min_element(times.begin(), times.end());
    r.steps = warm.steps;
    r.rhs_evaluations = warm.rhs_evaluations;
    br.ok = warm.ok;
    br.status = warm.status;
    br.message = warm.message;
    if (warm.ok && ref.ok) {
      const auto d = difference(warm, ref.state());
      r.position_error_m = d.position_m;
      r.velocity_error_mps = d.velocity_mps;
      r.mass_error_kg = d.mass_kg;
    } else {
      r.position_error_m = r.velocity_error_mps = r.mass_error_kg = nan;
    }
    if (!warm.ok) ++rep.failed;
    if (cfg.progress)
      cfg.progress(fmt::format("[{}/{}] {}: {} cpu median {:.4g} s, {} steps, {} rhs, position error {:.3g} m", i + 1, n,
                               st.label(), warm.ok ? "ok," : "FAILED (" + warm.status + ": " + warm.message + "),",
                               r.cpu_s_median, r.steps, r.rhs_evaluations, r.position_error_m));
    rep.rows.push_back(std::move(br));
  }
}

}  // namespace

std::string order_column(const BenchSetting& s) {
  if (s.method != scenario::Method::tsi) return "";
  return s.order > 0 ? std::to_string(s.order) : "auto";
}

std::string BenchSetting::label() const {
  switch (method) {
    case scenario::Method::rk4: return fmt::format("rk4 h={} s", g(step_s));
    case scenario::Method::tsi:
      return order > 0 ? fmt::format("tsi order {} tol={}", order, g(tolerance)) : fmt::format("tsi order auto tol={}", g(tolerance));
    default: return fmt::format("{} tol={}", scenario::to_string(method), g(tolerance));
  }
}

std::vector<BenchSetting> bench_settings(const BenchGrid& grid) {
  std::vector<scenario::Method> methods = grid.methods;
  if (methods.empty())
    methods = {scenario::Method::rk4, scenario::Method::rkf45, scenario::Method::rkf78, scenario::Method::dopri87,
               scenario::Method::tsi};
  std::vector<int> orders = grid.orders;
  if (orders.empty()) orders = {10, 15, 20, 25, 30};
  std::vector<double> tols = grid.tolerances;
  if (tols.empty()) tols = {1e-6, 1e-8, 1e-10, 1e-12, 1e-14};
  std::vector<double> steps = grid.steps;
  if (steps.empty()) steps = {1.0, 0.5, 0.25, 0.1};

  std::vector<BenchSetting> out;
  for (auto m : methods) {
    if (m == scenario::Method::rk4) {
      for (double h : steps) out.push_back({m, 0, 0.0, h});
    } else if (m == scenario::Method::tsi) {
      for (int o : orders)
        for (double t : tols) out.push_back({m, o, t, 0.0});
    } else {
      for (double t : tols) out.push_back({m, 0, t, 0.0});
    }
  }
  return out;
}

scenario::Integrator integrator_for(const scenario::Integrator& base, const BenchSetting& s) {
  scenario::Integrator ig = base;
  ig.method = s.method;
  if (s.method == scenario::Method::rk4) {
    ig.initial_step_s = s.step_s;
  } else {
    ig.rtol = s.tolerance;
    ig.order = s.method == scenario::Method::tsi ? s.order : base.order;
  }
  return ig;
}

StateDifference difference(const FinalState& a, const FinalState& b) {
  StateDifference d;
  double p = 0, v = 0;
  for (int i = 0; i < 3; ++i) {
    p += (a.position_m[i] - b.position_m[i]) * (a.position_m[i] - b.position_m[i]);
    v += (a.velocity_mps[i] - b.velocity_mps[i]) * (a.velocity_mps[i] - b.velocity_mps[i]);
  }
  d.position_m = std::sqrt(p);
  d.velocity_mps = std::sqrt(v);
  // Systems without a mass state (kepler, falling_body) have NaN mass columns: nothing to differ.
  d.mass_kg = (std::isnan(a.mass_kg) && std::isnan(b.mass_kg)) ? 0.0 : std::abs(a.mass_kg - b.mass_kg);
  return d;
}

BenchReport run_bench(const scenario::Scenario& s, const std::vector<BenchSetting>& settings, const BenchConfig& cfg) {
  BenchReport rep;
  if (s.kind == scenario::Kind::ascent && s.parameter_mode()) {
    // Nominal parameters; the reserve that covers the insertion burn, found once with the
    // scenario's integrator and then fixed, so the lift-off mass (and the ODE) is the same in
    // every setting: the evaluation's own lift-off mass (GLOM) with that reserve.
    const auto params = nominal_parameters(s);
    const AscentEvaluation ev = evaluate_ascent(s, params, -1.0, false, cfg.stop);
    const double reserve = ev.insertion_reserve_kg;
    ode::AscentConfig c = ascent_config_from_parameters(s, params, 0.0);
    c.initial_mass_kg = ev.glom_kg;
    const ode::AscentSystem sys(std::move(c));
    rep.system = "ascent (nominal parameters, insertion reserve fixed)";
    rep.insertion_reserve_kg = reserve;
    bench_system(sys, to_state<ode::AscentSystem::N>(sys.initial_state()), sys.config().end.end_time_s, s, settings, cfg,
                 rep);
    rep.interrupted = cfg.stop && cfg.stop->load();
    return rep;
  }
  visit_system(s, [&](const auto& sys, const auto& x0, double t_end) {
    using Sys = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<Sys, ode::AscentSystem>) rep.system = "ascent (explicit)";
    else rep.system = std::string(scenario::to_string(s.kind));
    bench_system(sys, x0, t_end, s, settings, cfg, rep);
  });
  rep.interrupted = cfg.stop && cfg.stop->load();
  return rep;
}

}  // namespace trajopt::mission
