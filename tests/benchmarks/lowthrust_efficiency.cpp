// VandenBroeck's efficiency comparison (§7.5.2, Tables 7.13/7.14) redone (docs/performance.md §3): constant
// tangential 0.15 N from the Asteroid orbit (scenarios/verification/lowthrust_tangential_asteroid),
// 10 years, variable step. CPU time per propagation vs the final-state error for
//   TSI (orders 10–25, automatic Taylor engine) and DOPRI8(7) (RK8(7)13M), in USM7 and Cartesian,
// over tolerances 1e-6 … 1e-15 (rtol, with half decades 3e-9 … 3e-11; absolute tolerances
// 1e-6 m, 1e-9 m/s, 1e-9 kg, and rtol itself for the USM7 quaternion components, whose scale
// is 1).
// Error = |r − r_ref| and |v − v_ref| at 10 years (final, not RMS: the seed shows the two have the
// same shape, §7.5.2). Reference: classical RK4 in long double on the same Cartesian right-hand
// side (ode::LowThrustCartesianSystem::rhs<long double>), fixed step 100 s (3 155 760 steps); its
// own error is estimated from the 200 s run (RK4: e(h) ≈ (e(2h) − e(h))/15) and printed.
//
// Rows TSIc-*: TSI with compiled kernels (TaylorOptions::compiled; compiled once, outside the
// timing, into TRAJOPT_KERNEL_CACHE), the same results as the TSI-* rows bit for bit.
// Output: the Google Benchmark table (time = CPU per propagation) with counters pos_err_m,
// vel_err_mps, steps, evals. Options: --benchmark_min_time=0.05s keeps a full sweep short.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "mission/lowthrust_from_scenario.hpp"
#include "mission/systems.hpp"
#include "ode/lowthrust.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;

ode::LowThrustConfig config() {
  const auto sc = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/lowthrust_tangential_asteroid.yaml");
  return mission::lowthrust_config(sc);
}

struct RefState {
  Vec3<double> r, v;
};

// Long-double RK4 on the Cartesian system (7 states), fixed step h to the end time.
RefState rk4_long_double(const ode::LowThrustCartesianSystem& sys, double h) {
  using L = long double;
  const auto x0d = sys.initial_state();
  std::array<L, 7> x{}, k1{}, k2{}, k3{}, k4{}, y{};
  for (int i = 0; i < 7; ++i) x[static_cast<std::size_t>(i)] = x0d[static_cast<std::size_t>(i)];
  const ode::LowThrustMode m{0};
  const double T = sys.config().end_time_s;
  const long n = std::lround(T / h);
  const L hl = static_cast<L>(T) / n;
  for (long s = 0; s < n; ++s) {
    const L t = hl * s;
    sys.rhs(t, x.data(), k1.data(), m);
    for (int i = 0; i < 7; ++i) y[i] = x[i] + 0.5L * hl * k1[i];
    sys.rhs(t + 0.5L * hl, y.data(), k2.data(), m);
    for (int i = 0; i < 7; ++i) y[i] = x[i] + 0.5L * hl * k2[i];
    sys.rhs(t + 0.5L * hl, y.data(), k3.data(), m);
    for (int i = 0; i < 7; ++i) y[i] = x[i] + hl * k3[i];
    sys.rhs(t + hl, y.data(), k4.data(), m);
    for (int i = 0; i < 7; ++i) x[i] += hl / 6.0L * (k1[i] + 2.0L * k2[i] + 2.0L * k3[i] + k4[i]);
  }
  return {{double(x[0]), double(x[1]), double(x[2])}, {double(x[3]), double(x[4]), double(x[5])}};
}

RefState reference;

integrators::ToleranceSettings tolerances(double tol) {
  integrators::ToleranceSettings t;
  t.rtol = tol;
  t.atol_position_m = 1e-6;
  t.atol_velocity_mps = 1e-9;
  t.atol_mass_kg = 1e-9;
  t.atol_other = tol;  // unit quaternion
  return t;
}

integrators::StepControl control() {
  integrators::StepControl c;
  c.initial_step_s = 100.0;
  c.max_step_s = 1e7;
  return c;
}

template <class Sys, class Stepper>
integrators::PropagationResult<Sys> run_once(const Sys& sys, Stepper& st) {
  integrators::PropagateOptions o;
  o.t_end = sys.config().end_time_s;
  o.initial_step_s = 100.0;
  return integrators::propagate(sys, st, 0.0, mission::to_state<Sys::N>(sys.initial_state()), o);
}

template <class Sys>
void finish_counters(benchmark::State& state, const Sys& sys, const integrators::PropagationResult<Sys>& res) {
  const auto c = sys.cartesian(res.x.data());
  state.counters["pos_err_m"] = norm(c.r - reference.r);
  state.counters["vel_err_mps"] = norm(c.v - reference.v);
  state.counters["steps"] = static_cast<double>(res.counters.steps);
  state.counters["evals"] = static_cast<double>(res.counters.rhs_evaluations);
  if (!res.success()) state.SkipWithError(res.message.c_str());
}

template <class Sys>
void bench_tsi(benchmark::State& state, int order, double tol, bool compiled = false) {
  const Sys sys(config());
  taylor::TaylorOptions opt;
  opt.order = order;
  opt.compiled = compiled;
  taylor::TaylorStepper<Sys> st(tolerances(tol), control(), opt);
  auto res = run_once(sys, st);  // records the tape (once per mode) outside the timing
  for (auto _ : state) {
    st.clear_counters();
    res = run_once(sys, st);
    benchmark::DoNotOptimize(res.x.data());
  }
  finish_counters(state, sys, res);
}

template <class Sys>
void bench_rk(benchmark::State& state, double tol) {
  const Sys sys(config());
  integrators::rk::DOPRI87Stepper<Sys> st(tolerances(tol), control());
  auto res = run_once(sys, st);
  for (auto _ : state) {
    res = run_once(sys, st);
    benchmark::DoNotOptimize(res.x.data());
  }
  finish_counters(state, sys, res);
}

}  // namespace

int main(int argc, char** argv) {
  const ode::LowThrustCartesianSystem ref_sys(config());
  const RefState r2 = rk4_long_double(ref_sys, 200.0);
  reference = rk4_long_double(ref_sys, 100.0);
  std::printf("reference: long-double RK4, h = 100 s; |r(100) - r(200)| = %.3e m, |v(100) - v(200)| = %.3e m/s "
              "(estimated error of the 100 s reference: /15)\n",
              norm(reference.r - r2.r), norm(reference.v - r2.v));
  // decades, and half decades where the 1 km comparison is made
  const std::vector<double> tols{1e-6, 1e-7, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15};
  char name[96];
  for (double tol : tols) {
    std::snprintf(name, sizeof name, "RK-USM/tol:%.0e", tol);
    benchmark::RegisterBenchmark(name, [tol](benchmark::State& s) { bench_rk<ode::LowThrustUsmSystem>(s, tol); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    std::snprintf(name, sizeof name, "RK-Cart/tol:%.0e", tol);
    benchmark::RegisterBenchmark(name, [tol](benchmark::State& s) { bench_rk<ode::LowThrustCartesianSystem>(s, tol); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
  }
  for (int order : {10, 12, 13, 14, 15, 16, 18, 20, 22, 25})
    for (double tol : tols) {
      std::snprintf(name, sizeof name, "TSI-USM/order:%d/tol:%.0e", order, tol);
      benchmark::RegisterBenchmark(name, [order, tol](benchmark::State& s) { bench_tsi<ode::LowThrustUsmSystem>(s, order, tol); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
      std::snprintf(name, sizeof name, "TSI-Cart/order:%d/tol:%.0e", order, tol);
      benchmark::RegisterBenchmark(name, [order, tol](benchmark::State& s) { bench_tsi<ode::LowThrustCartesianSystem>(s, order, tol); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
      std::snprintf(name, sizeof name, "TSIc-USM/order:%d/tol:%.0e", order, tol);
      benchmark::RegisterBenchmark(name, [order, tol](benchmark::State& s) { bench_tsi<ode::LowThrustUsmSystem>(s, order, tol, true); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
      std::snprintf(name, sizeof name, "TSIc-Cart/order:%d/tol:%.0e", order, tol);
      benchmark::RegisterBenchmark(name, [order, tol](benchmark::State& s) { bench_tsi<ode::LowThrustCartesianSystem>(s, order, tol, true); })->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
