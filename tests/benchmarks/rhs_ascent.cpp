// Cost of one evaluation of the ascent right-hand side, AscentSystem::rhs<double> (docs/performance.md §6),
// in the mode mix of V2 (mav_two_stage_gravity_turn): the (t, x, mode) of every
// RHS call of an RKF7(8) propagation at rtol 1e-10 is recorded once (a recording wrapper around
// the system), then replayed in a loop. Also per kind of mode, and Kepler's two-body RHS as the
// cheapest baseline. Reports ns per call.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/simple_systems.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "ode/two_body.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;

struct Call {
  double t;
  std::array<double, 7> x;
  ode::AscentMode mode;
};

// HybridSystem wrapper that records every RHS call (setup only, never timed).
struct Recording {
  static constexpr int N = ode::AscentSystem::N;
  static constexpr int max_switches = ode::AscentSystem::max_switches;
  static constexpr auto state_kinds = ode::AscentSystem::state_kinds;
  using Mode = ode::AscentMode;
  const ode::AscentSystem* sys;
  std::vector<Call>* calls;
  Mode initial_mode(double t, const double* x) const { return sys->initial_mode(t, x); }
  template <class S>
  void rhs(const S& t, const S* x, S* dx, const Mode& m) const {
    Call c{t, {}, m};
    for (int i = 0; i < N; ++i) c.x[static_cast<std::size_t>(i)] = x[i];
    calls->push_back(c);
    sys->rhs(t, x, dx, m);
  }
  int num_switches(const Mode& m) const { return sys->num_switches(m); }
  template <class S>
  void switching(const S& t, const S* x, const Mode& m, S* g) const {
    sys->switching(t, x, m, g);
  }
  double next_time_event(double t, const Mode& m) const { return sys->next_time_event(t, m); }
  ode::EventAction on_time_event(double t, double* x, Mode& m) const { return sys->on_time_event(t, x, m); }
  ode::EventAction on_switch(int i, int d, double t, double* x, Mode& m) const { return sys->on_switch(i, d, t, x, m); }
};
static_assert(ode::HybridSystem<Recording>);

struct V2Calls {
  ode::AscentSystem sys;
  std::vector<Call> all, burn_angles, burn_along_vg, coast;
  V2Calls()
      : sys(mission::ascent_config_explicit(scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) +
                                                                    "/scenarios/verification/mav_two_stage_gravity_turn.yaml"))) {
    Recording rec{&sys, &all};
    integrators::ToleranceSettings tol;
    tol.rtol = 1e-10;
    integrators::rk::RKF78Stepper<Recording> st(tol);
    integrators::PropagateOptions opt;
    opt.t_end = sys.config().end.end_time_s;
    const Eigen::Matrix<double, 7, 1> x0 = mission::to_state<7>(sys.initial_state());
    integrators::propagate(rec, st, 0.0, x0, opt);
    for (const auto& c : all) {
      if (c.mode.burn < 0) coast.push_back(c);
      else if (sys.config().phases[static_cast<std::size_t>(c.mode.phase)].law == models::SteeringLaw::along_ground_velocity)
        burn_along_vg.push_back(c);
      else burn_angles.push_back(c);
    }
  }
};

const V2Calls& v2() {
  static const V2Calls c;
  return c;
}

void replay(benchmark::State& state, const std::vector<Call>& calls) {
  const auto& sys = v2().sys;
  std::array<double, 7> dx{};
  for (auto _ : state) {
    for (const auto& c : calls) {
      sys.rhs(c.t, c.x.data(), dx.data(), c.mode);
      benchmark::DoNotOptimize(dx);
    }
  }
  state.counters["calls"] = static_cast<double>(calls.size());
  state.counters["ns_per_rhs"] = benchmark::Counter(static_cast<double>(calls.size()) * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_AscentRhs_V2Mix(benchmark::State& s) { replay(s, v2().all); }
void BM_AscentRhs_BurnAngles(benchmark::State& s) { replay(s, v2().burn_angles); }
void BM_AscentRhs_BurnAlongVG(benchmark::State& s) { replay(s, v2().burn_along_vg); }
void BM_AscentRhs_CoastWithDrag(benchmark::State& s) { replay(s, v2().coast); }

void BM_TwoBodyRhs(benchmark::State& state) {
  const ode::TwoBodySystem sys;
  const auto x0 = sys.initial_state();
  std::array<double, 6> x = x0, dx{};
  for (auto _ : state) {
    sys.rhs(0.0, x.data(), dx.data(), ode::TwoBodySystem::Mode{});
    benchmark::DoNotOptimize(dx);
    x[0] += 1e-9 * dx[3];  // vary the input a little so the call cannot be hoisted
  }
}

BENCHMARK(BM_AscentRhs_V2Mix);
BENCHMARK(BM_AscentRhs_BurnAngles);
BENCHMARK(BM_AscentRhs_BurnAlongVG);
BENCHMARK(BM_AscentRhs_CoastWithDrag);
BENCHMARK(BM_TwoBodyRhs);

}  // namespace

BENCHMARK_MAIN();
