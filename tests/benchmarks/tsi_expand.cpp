// Cost of one TSI expansion on V2 (mav_two_stage_gravity_turn) in RHS-evaluation equivalents
// (docs/performance.md §2): every mode's tape is taken from a TSI order-20 propagation (the
// stepper's own TaylorSystem, so the tapes of exactly the modes flown), then for each order the
// expansion at the first step of the mode (one mode per row: the mode's live operations, µs per
// expansion, µs per double RHS in that mode, ratio), and the cost of recording a tape (tracing
// the model code) against building its TaylorTape. Second argument 1: the same expansions by
// compiled kernels (TaylorTape::set_compiled; compiled before the timing, into
// TRAJOPT_KERNEL_CACHE). BM_Interleaved: the interpreter against the compiled kernels on V2's modes
// (all in turn, as bench_tsi_expand's table) and on the 10-year low-thrust tape (Cartesian), in
// interleaved rounds: min and median per expansion over 15 rounds, the ratio of the medians.
//   bench_tsi_expand [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/lowthrust_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "ode/ascent.hpp"
#include "ode/lowthrust.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;
using Sys = ode::AscentSystem;
using State7 = Eigen::Matrix<double, 7, 1>;

struct Sample {
  Sys::Mode mode;
  double t;
  State7 x;
};

struct Fixture {
  scenario::Scenario sc;
  Sys sys;
  std::vector<Sample> samples;  // the first step of every distinct tape key
  Fixture()
      : sc(scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml",
                                   {"integrator.method=tsi", "integrator.tolerance=1e-10"})),
        sys(mission::ascent_config_explicit(sc)) {
    // Step by hand through the driver's stepper: the sampling recorder sees every step start.
    struct Rec {
      Fixture* f;
      std::map<decltype(std::declval<const Sys&>().tape_key(Sys::Mode{})), bool> seen;
      void sample(double t, const State7& x, const Sys::Mode& m, integrators::SampleKind k) {
        // grid samples only: interior points (not the pad, where V_G = 0 needs the one-sided √)
        if (k == integrators::SampleKind::grid && seen.emplace(f->sys.tape_key(m), true).second) f->samples.push_back({m, t, x});
      }
      void event(const integrators::EventRecord&) {}
    } rec{this, {}};
    integrators::ToleranceSettings tol;
    tol.rtol = 1e-10;
    taylor::TaylorStepper<Sys> st(tol, {}, {.order = 20});
    integrators::PropagateOptions opt;
    opt.t_end = sys.config().end.end_time_s;
    opt.sample_step_s = 1.0;
    const auto a = sys.initial_state();
    (void)integrators::propagate(sys, st, 0.0, State7(a.data()), opt, rec);
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

// thread CPU time per call (the machine is shared: wall time would count other processes)
double seconds_per(auto&& f, int n) {
  const double t0 = mission::thread_cpu_seconds();
  for (int i = 0; i < n; ++i) f();
  return (mission::thread_cpu_seconds() - t0) / n;
}

void BM_ExpandAllModes(benchmark::State& state) {
  Fixture& fx = fixture();
  const int order = static_cast<int>(state.range(0));
  const bool compiled = state.range(1) != 0;  // compiled kernels (compiled_kernel.hpp), built here, outside the timing
  std::vector<taylor::TaylorTape> tapes;
  for (const auto& s : fx.samples) tapes.emplace_back(taylor::record_tape(fx.sys, s.mode), Sys::N, order);
  for (std::size_t i = 0; i < tapes.size(); ++i) {
    tapes[i].set_compiled(compiled);
    (void)tapes[i].expand(fx.samples[i].t, fx.samples[i].x.data());
  }
  double rhs_s = 0, exp_s = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < tapes.size(); ++i) {
      const auto& s = fx.samples[i];
      (void)tapes[i].expand(s.t, s.x.data());
      benchmark::DoNotOptimize(tapes[i].state_series(0)[order]);
    }
  }
  // per-mode table (thread CPU time of long loops)
  std::printf("\norder %d%s: %zu modes\n%4s %6s %6s %10s %10s %8s\n", order, compiled ? " (compiled kernels)" : "", tapes.size(), "mode", "phase", "ops", "expand_us",
              "rhs_us", "ratio");
  for (std::size_t i = 0; i < tapes.size(); ++i) {
    const auto& s = fx.samples[i];
    State7 dx;
    const double te = seconds_per([&] { (void)tapes[i].expand(s.t, s.x.data()); }, 2000);
    const double tr = seconds_per(
        [&] {
          fx.sys.rhs(s.t, s.x.data(), dx.data(), s.mode);
          benchmark::DoNotOptimize(dx.data());
        },
        200000);
    exp_s += te;
    rhs_s += tr;
    std::printf("%4zu %6d %6zu %10.3f %10.4f %8.1f\n", i, s.mode.phase, tapes[i].num_live_operations(), te * 1e6, tr * 1e6,
                te / tr);
  }
  std::printf("all modes: expansion %.3f us, rhs %.4f us, ratio %.1f RHS evaluations per expansion\n",
              exp_s * 1e6 / static_cast<double>(tapes.size()), rhs_s * 1e6 / static_cast<double>(tapes.size()), exp_s / rhs_s);
  state.counters["rhs_equiv"] = exp_s / rhs_s;
}
BENCHMARK(BM_ExpandAllModes)->ArgsProduct({{10, 20, 30}, {0, 1}})->Iterations(200)->Unit(benchmark::kMicrosecond);

// One tape per (t, x) point, expanded by the interpreter or by kernels (BM_Interleaved).
struct TapeSet {
  std::vector<taylor::TaylorTape> tapes;
  std::vector<double> t;
  std::vector<std::vector<double>> x;
  void expand_all() {
    for (std::size_t i = 0; i < tapes.size(); ++i) {
      (void)tapes[i].expand(t[i], x[i].data());
      benchmark::DoNotOptimize(tapes[i].state_series(0)[tapes[i].order()]);
    }
  }
};

void print_interleaved(const char* name, int order, std::vector<TapeSet>& sets, int calls) {
  const char* way[] = {"interpreted", "compiled"};
  std::vector<std::vector<double>> us(sets.size());
  for (int round = 0; round < 15; ++round)
    for (std::size_t w = 0; w < sets.size(); ++w)
      us[w].push_back(1e6 * seconds_per([&] { sets[w].expand_all(); }, calls) / static_cast<double>(sets[w].tapes.size()));
  std::vector<double> med(sets.size());
  for (std::size_t w = 0; w < sets.size(); ++w) {
    std::sort(us[w].begin(), us[w].end());
    med[w] = us[w][us[w].size() / 2];
  }
  std::printf("%-10s order %2d:", name, order);
  for (std::size_t w = 0; w < sets.size(); ++w)
    std::printf("  %s %.3f / %.3f us (%.2fx)", way[w], us[w].front(), med[w], med[w] / med[0]);
  std::printf("   [min / median per expansion, ratio of medians]\n");
}

// Every state series of both ways is the same double (checked here, asserted in the tests).
bool same_series(const TapeSet& p, const TapeSet& q) {
  for (std::size_t i = 0; i < p.tapes.size(); ++i)
    for (int s = 0; s < p.tapes[i].num_states(); ++s)
      for (int k = 0; k <= p.tapes[i].order(); ++k)
        if (!(p.tapes[i].state_series(s)[k] == q.tapes[i].state_series(s)[k])) return false;
  return true;
}

void BM_Interleaved(benchmark::State& state) {
  const int order = static_cast<int>(state.range(0));
  auto build = [&](auto&& make, std::size_t n) {
    std::vector<TapeSet> sets(2);
    for (int w = 0; w < 2; ++w) {
      for (std::size_t i = 0; i < n; ++i) make(sets[static_cast<std::size_t>(w)], i);
      for (auto& t : sets[static_cast<std::size_t>(w)].tapes) t.set_compiled(w == 1);
      sets[static_cast<std::size_t>(w)].expand_all();  // compiles the kernels, outside the timing
    }
    if (!same_series(sets[0], sets[1])) std::printf("DIFFERENT SERIES at order %d\n", order);
    return sets;
  };
  Fixture& fx = fixture();
  auto v2 = build(
      [&](TapeSet& s, std::size_t i) {
        const auto& smp = fx.samples[i];
        s.tapes.emplace_back(taylor::record_tape(fx.sys, smp.mode), Sys::N, order);
        s.t.push_back(smp.t);
        s.x.emplace_back(smp.x.data(), smp.x.data() + Sys::N);
      },
      fx.samples.size());
  const auto lsc = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/lowthrust_tangential_asteroid.yaml");
  const ode::LowThrustCartesianSystem lsys(mission::lowthrust_config(lsc));
  auto lt = build(
      [&](TapeSet& s, std::size_t) {
        const auto x0 = lsys.initial_state();
        s.tapes.emplace_back(taylor::record_tape(lsys, ode::LowThrustMode{0}), ode::LowThrustCartesianSystem::N, order);
        s.t.push_back(0.0);
        s.x.emplace_back(x0.begin(), x0.end());
      },
      1);
  for (auto _ : state) {
    print_interleaved("V2", order, v2, 100);
    print_interleaved("low thrust", order, lt, 1000);
  }
}
BENCHMARK(BM_Interleaved)->ArgsProduct({{10, 12, 15, 20}})->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_RecordAllModes(benchmark::State& state) {
  Fixture& fx = fixture();
  for (auto _ : state)
    for (const auto& s : fx.samples) {
      taylor::Tape t = taylor::record_tape(fx.sys, s.mode);
      benchmark::DoNotOptimize(t.size());
    }
  state.counters["modes"] = static_cast<double>(fx.samples.size());
}
BENCHMARK(BM_RecordAllModes)->Unit(benchmark::kMicrosecond);

void BM_BuildAllModes(benchmark::State& state) {  // record + TaylorTape (what a cache miss costs)
  Fixture& fx = fixture();
  for (auto _ : state)
    for (const auto& s : fx.samples) {
      taylor::TaylorTape t(taylor::record_tape(fx.sys, s.mode), Sys::N, 20);
      benchmark::DoNotOptimize(t.num_live_operations());
    }
}
BENCHMARK(BM_BuildAllModes)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
