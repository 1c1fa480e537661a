// The sources' research question, measured (docs/performance.md §2): on V2
// (mav_two_stage_gravity_turn) CPU time and final-state error of TSI (orders 10–30) against
// RKF4(5), RKF7(8) and DOPRI8(7) over tolerances 1e-6…1e-14, through the mission layer exactly as
// `trajopt propagate` runs it (stepper built per propagation, no trajectory sampling).
//
// Error: final position error [m] against a reference computed at much tighter settings
// (TSI order 30 at 1e-16 — checked against DOPRI8(7) at 1e-14, printed). Tolerances: rtol = tol,
// atol_position = tol·1 km, atol_velocity = tol·1 m/s, atol_mass = tol·1 kg (so rtol·|r| governs
// position, as |r| ≈ 3.4e6 m).
//
// Method "tsi_fresh" is TSI with the thread's tape cache held busy, so every propagation records
// and builds its tapes anew (what with_stepper() did before the cache): the before/after of the
// tape reuse, in the same process.
//
// After the Google Benchmark runs, main() prints the work–precision table and compares methods
// at EQUAL ACCURACY: each method's log(CPU time) vs log(error) curve is interpolated linearly at
// the error that TSI reaches (per TSI point), and the ratio time(RK)/time(TSI) is printed.
//   bench_tsi_vs_rk [--benchmark_filter=...] [--benchmark_min_time=0.05]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;
using State7 = Eigen::Matrix<double, 7, 1>;

const std::string& scenario_path() {
  static const std::string p = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml";
  return p;
}

scenario::Scenario load(const std::string& method, double tol, int order) {
  char b[6][80];
  std::snprintf(b[0], sizeof b[0], "integrator.method=%s", method.c_str());
  std::snprintf(b[1], sizeof b[1], "integrator.tolerance=%.17g", tol);
  std::snprintf(b[2], sizeof b[2], "integrator.atol_position_m=%.17g", tol * 1e3);
  std::snprintf(b[3], sizeof b[3], "integrator.atol_velocity_mps=%.17g", tol);
  std::snprintf(b[4], sizeof b[4], "integrator.atol_mass_kg=%.17g", tol);
  std::snprintf(b[5], sizeof b[5], "integrator.order=%d", order > 0 ? order : 20);
  return scenario::load_scenario(scenario_path(), {b[0], b[1], b[2], b[3], b[4], b[5]});
}

struct Run {
  State7 x;
  mission::PropagationReport rep;
};

Run propagate(const ode::AscentSystem& sys, const scenario::Integrator& in) {
  const auto a = sys.initial_state();
  const State7 x0(a.data());
  Run r;
  r.rep = mission::run_propagation(sys, in, 0.0, x0, sys.config().end.end_time_s, 0.0, false);
  for (int i = 0; i < 7; ++i) r.x[i] = r.rep.final_x[static_cast<std::size_t>(i)];
  return r;
}

const State7& reference() {
  static const State7 ref = [] {
    const auto s = load("tsi", 1e-16, 30);
    const ode::AscentSystem sys(mission::ascent_config_explicit(s));
    const State7 x = propagate(sys, s.integrator).x;
    const auto sd = load("dopri87", 1e-14, 0);
    const State7 xd = propagate(sys, sd.integrator).x;
    std::printf("reference TSI order 30 rtol 1e-16 vs DOPRI8(7) 1e-14: |dr| %.3e m, |dv| %.3e m/s\n",
                (x.head<3>() - xd.head<3>()).norm(), (x.segment<3>(3) - xd.segment<3>(3)).norm());
    return x;
  }();
  return ref;
}

struct Point {
  std::string method;
  int order;
  double tol, cpu_s, err_m;
  std::int64_t steps, evals;
};
// one point per configuration (Google Benchmark calls a benchmark several times: the last wins)
std::map<std::string, Point>& point_map() {
  static std::map<std::string, Point> p;
  return p;
}

void BM_Propagate(benchmark::State& state, std::string method, double tol, int order) {
  const bool fresh = method == "tsi_fresh";
  const auto s = load(fresh ? "tsi" : method, tol, order);
  auto& cache = taylor::thread_tape_cache<ode::AscentSystem>();
  const bool was_in_use = cache.in_use;
  if (fresh) cache.in_use = true;
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const State7& ref = reference();
  Run r;
  double cpu = 0.0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const double c0 = mission::thread_cpu_seconds();
    r = propagate(sys, s.integrator);
    cpu += mission::thread_cpu_seconds() - c0;
    ++n;
    benchmark::DoNotOptimize(r.x.data());
  }
  cache.in_use = was_in_use;
  const double err = (r.x.head<3>() - ref.head<3>()).norm();
  state.counters["err_m"] = err;
  state.counters["steps"] = static_cast<double>(r.rep.counters.steps);
  state.counters["evals"] = static_cast<double>(r.rep.counters.rhs_evaluations);
  char key[64];
  std::snprintf(key, sizeof key, "%s/%d/%.3g", method.c_str(), order, tol);
  point_map()[key] = {
      method, order, tol, cpu / static_cast<double>(n), err, r.rep.counters.steps, r.rep.counters.rhs_evaluations};
}

// log-log interpolation of time at error e on a method's (err, time) points; < 0 if outside
double time_at_error(std::vector<Point> pts, double e) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.err_m > b.err_m; });
  // monotone envelope: keep points that improve on the error of the cheaper ones
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double e0 = pts[i].err_m, e1 = pts[i + 1].err_m;
    if (e >= e1 && e <= e0 && e0 > e1) {
      const double w = (std::log(e) - std::log(e0)) / (std::log(e1) - std::log(e0));
      return std::exp(std::log(pts[i].cpu_s) + w * (std::log(pts[i + 1].cpu_s) - std::log(pts[i].cpu_s)));
    }
  }
  return -1.0;
}

void report() {
  std::vector<Point> P;
  for (const auto& [k, p] : point_map()) P.push_back(p);
  std::sort(P.begin(), P.end(), [](const Point& a, const Point& b) {
    return a.method != b.method ? a.method < b.method : a.order != b.order ? a.order < b.order : a.tol > b.tol;
  });
  std::printf("\nwork-precision (V2, final position error vs reference)\n");
  std::printf("%-8s %5s %8s %12s %12s %7s %7s\n", "method", "order", "tol", "cpu_us", "err_m", "steps", "evals");
  for (const auto& p : P)
    std::printf("%-8s %5d %8.0e %12.2f %12.3e %7lld %7lld\n", p.method.c_str(), p.order, p.tol, p.cpu_s * 1e6, p.err_m,
                static_cast<long long>(p.steps), static_cast<long long>(p.evals));
  std::map<std::string, std::vector<Point>> rk;
  for (const auto& p : P)
    if (p.method.rfind("tsi", 0) != 0) rk[p.method].push_back(p);
  std::printf("\nequal accuracy: time(RK at the TSI point's error) / time(TSI)\n");
  std::printf("%-9s %5s %8s %12s %12s", "method", "order", "tol", "err_m", "tsi_us");
  for (const auto& [m, v] : rk) std::printf(" %10s", m.c_str());
  std::printf("\n");
  for (const auto& p : P) {
    if (p.method.rfind("tsi", 0) != 0) continue;
    std::printf("%-9s %5d %8.0e %12.3e %12.2f", p.method.c_str(), p.order, p.tol, p.err_m, p.cpu_s * 1e6);
    for (const auto& [m, v] : rk) {
      const double t = time_at_error(v, p.err_m);
      if (t > 0) std::printf(" %10.2f", t / p.cpu_s);
      else std::printf(" %10s", "-");
    }
    std::printf("\n");
  }
}

const int registered = [] {
  const std::vector<double> tols{1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14};
  for (const char* m : {"rkf45", "rkf78", "dopri87"})
    for (double tol : tols) {
      char name[64];
      std::snprintf(name, sizeof name, "%s/tol:%.0e", m, tol);
      benchmark::RegisterBenchmark(name, BM_Propagate, std::string(m), tol, 0)->Unit(benchmark::kMicrosecond);
    }
  for (const char* m : {"tsi", "tsi_fresh"})
    for (int order : {10, 15, 20, 25, 30})
      for (double tol : tols) {
        char name[64];
        std::snprintf(name, sizeof name, "%s/order:%d/tol:%.0e", m, order, tol);
        benchmark::RegisterBenchmark(name, BM_Propagate, std::string(m), tol, order)->Unit(benchmark::kMicrosecond);
      }
  return 0;
}();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  report();
  return 0;
}
